# evaluate.pad_model soft (the SAPIEN engine only, so far): bench/validation/bench_analytic.py --config
evaluate:
  pad_model: soft
