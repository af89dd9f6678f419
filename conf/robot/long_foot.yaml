# An example of your own robot (docs/robot.md): the paper's robot with a 90 mm foot instead of 60 mm (the
# same ABS: 25.5 g), everything else as Table 1: `python -m pipeline robot=long_foot`.
defaults:
  - paper
  - _self_
name: long_foot
foot: {width: 90.0, depth: 20.0, height: 15.0, mass: 25.5}   # OUR CHOICE: a longer lever for the toe
