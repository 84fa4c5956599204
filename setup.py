"""The one build step pyproject.toml cannot declare: the built-in grippers travel in the wheel.

Their one source is ``data/grippers/<name>/`` (gripper.yaml, README, fit scripts), where the
workflow (``gripper_dir: data/grippers``), the tests and the benches find them in a checkout. A
wheel has no checkout beside it, so the build copies that folder into the package as
``graspfactory/builtin_grippers/``, where :func:`graspfactory.grippers.builtin_gripper_root` finds
it with ``importlib.resources``. An editable install reads ``data/grippers`` in place.
"""

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

GRIPPERS = Path(__file__).resolve().parent / "data" / "grippers"


class BuildPyWithGrippers(build_py):
    def run(self):
        super().run()
        if not self.editable_mode:
            shutil.copytree(GRIPPERS, Path(self.build_lib) / "graspfactory" / "builtin_grippers", dirs_exist_ok=True,
                            ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))


setup(cmdclass={"build_py": BuildPyWithGrippers})
