"""animkit from Python: scenes, sampling, skinning, IK, motion capture and rendering over numpy.

    import animkit
    scene = animkit.load("CesiumMan.glb")
    world = scene.sample(0, [0.0, 0.5, 1.0])        # (3, J, 4, 4) float32 world matrices
    posed = scene.pose(0, 0.5, skinning="dqs")      # node worlds and posed vertices per primitive
    image = animkit.render(scene, 0, 0.5)           # (240, 320, 3) uint8

Arrays: float32 where the data is float (meshes, matrices of scenes), float64 in solvers (IK,
markers). Arrays a scene holds are read-only views that keep it alive; results are new arrays.
Bad input raises animkit.InputError (a ValueError with .file, .place and .problem); warnings
are Python warnings of category animkit.AnimkitWarning. Long calls release the GIL.
"""
from ._animkit import (  # noqa: F401  (the public API)
    AnimkitWarning,
    Clip,
    EnvironmentFailure,
    InputError,
    Scene,
    __version__,
    build_info,
    ik,
    load,
    markers,
    mocap,
    plot,
    render,
    skin,
)

__all__ = ["AnimkitWarning", "Clip", "EnvironmentFailure", "InputError", "Scene", "__version__", "batch", "build_info", "ik", "load",
           "markers", "mocap", "plot", "render", "skin"]


def __getattr__(name):
    # animkit.batch imports distributed (slow, and not needed by most users): on first use only.
    if name == "batch":
        import importlib
        return importlib.import_module(".batch", __name__)
    raise AttributeError(f"module 'animkit' has no attribute {name!r}")
