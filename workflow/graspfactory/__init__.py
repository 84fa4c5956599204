"""graspfactory: CAD meshes in, simulated 6-DoF parallel-jaw grasps out.

Data flows one way through the stages; no module imports a later stage:

    objects -> mesh.repair -> mesh.decimate -> grasps.sample -> grasps.collide -> grasps.cluster
            -> physics (decompose, evaluate) -> dataset (split, merge, stats, exchange, readers)

Every stage reads and writes its artifacts through :mod:`graspfactory.store`.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("graspfactory")
except PackageNotFoundError:  # running from a source tree without install
    __version__ = "0.0.0+unknown"



def load(path):
    """Open a merged dataset store; see :mod:`graspfactory.dataset.load`."""
    from .dataset.load import load as _load

    return _load(path)


__all__ = ["__version__", "load"]
