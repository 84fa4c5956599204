# evaluate.pad_model soft (the SAPIEN and MuJoCo engines; MJX builds box only): bench/validation/bench_analytic.py --config
evaluate:
  pad_model: soft
