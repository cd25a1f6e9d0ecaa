# Runout validation study: the USGS flume with an erodible bed (abstract section 4.2).
# snakemake --configfile config/validation_runout.yaml
study: dfpipe runout validation
scenes:
  - flume_erodible
scene_dir: config/scenes
report:
  enabled: false
