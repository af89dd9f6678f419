# `robust=off`: no ensemble stage (the nominal study only).
defaults:
  - default
  - _self_
enabled: false
