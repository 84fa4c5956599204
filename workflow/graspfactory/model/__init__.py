"""The learned baseline generator: a point-cloud encoder and a conditional flow over the grasp
(:mod:`.flow`), trained on a dataset's train split by ``graspfactory train`` (:mod:`.train`) and
scored by ``graspfactory benchmark`` through the entry point the training writes. Needs PyTorch
(the ``torch`` extra)."""
