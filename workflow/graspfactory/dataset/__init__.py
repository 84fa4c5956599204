"""The dataset stages: split, merge, stats and plots, ACRONYM exchange, diff, and the readers.

Only these modules aggregate across objects; they read the per-object stores and never write them.
"""
