"""Physics evaluation: one protocol (``protocol.py``) that every engine (``engines/``) drives, one
hand description (``hand.py``) that every engine builds, the robust label, the stages and the
recordings."""
