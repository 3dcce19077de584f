# metrics.csv (pandas) per run, tqdm progress bar, checkpoint after every update.
defaults:
  - logger_schema
  - _self_
