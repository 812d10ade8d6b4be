"""ngslce: high-order finite elements for light-driven self-oscillation of LCE beams (NGSolve).

The package's parts: :mod:`ngslce.scene` (what to simulate), :mod:`ngslce.geometry` (meshes),
:mod:`ngslce.physics` (one module per physics), :mod:`ngslce.simulation` (builds the scene's physics and
runs it), :mod:`ngslce.io` (HDF5 results) and :mod:`ngslce.cli` (the ``ngslce`` command).
"""

__version__ = "0.1.0"

from .scene import Scene, load_scene, loads_scene  # noqa: E402
from .schema import SceneError  # noqa: E402

__all__ = ["Scene", "SceneError", "load_scene", "loads_scene", "__version__"]
