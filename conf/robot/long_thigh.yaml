# An example of your own robot (docs/robot.md): the paper's robot with the thigh 20 % longer, the shank 10 %
# shorter (each of the same ABS section, its mass in proportion) and a 25 g foot, everything else as Table 1:
# `python -m pipeline.jump robot=long_thigh sim=mujoco`. Its pulleys, grids and designs follow the links.
defaults:
  - paper
  - _self_
name: long_thigh
thigh: {width: 30.0, depth: 20.0, height: 136.5, mass: 30.0}     # OUR CHOICE: 1.2 x 113.75 mm, 1.2 x 25 g
shank: {width: 20.0, depth: 20.0, height: 73.125, mass: 13.5}    # OUR CHOICE: 0.9 x 81.25 mm, 0.9 x 15 g
foot: {width: 60.0, depth: 20.0, height: 15.0, mass: 25.0}       # OUR CHOICE: a heavier foot (Table 1: 17 g)
