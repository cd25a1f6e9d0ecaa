# Default study: the chain on one small synthetic scene (see README.md).
study: dfpipe default study
scenes:
  - valley
scene_dir: config/scenes
