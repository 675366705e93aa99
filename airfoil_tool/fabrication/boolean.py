"""Boolean operations on closed meshes through trimesh's ``manifold`` engine (the manifold3d
package): exact, and a closed result for closed inputs. Without manifold3d every operation is an
:class:`~airfoil_tool.errors.EnvironmentProblem` that names what to install."""

from __future__ import annotations

from airfoil_tool.errors import EnvironmentProblem

INSTALL_HINT = ("boolean operations on the wing need the Python package manifold3d: "
                "pip install 'airfoil-tool[fab]' (or pip install 'manifold3d>=2.3')")


def require_backend() -> None:
    """Raise :class:`EnvironmentProblem` unless the manifold3d boolean backend imports."""
    try:
        import manifold3d  # noqa: F401
    except ImportError:
        raise EnvironmentProblem(INSTALL_HINT) from None


def _run(op: str, meshes):
    import trimesh

    require_backend()
    meshes = [m for m in meshes if m is not None]
    if len(meshes) == 1:
        return meshes[0].copy()
    fn = {"difference": trimesh.boolean.difference, "union": trimesh.boolean.union,
          "intersection": trimesh.boolean.intersection}[op]
    return fn(meshes, engine="manifold", check_volume=False)


def difference(a, cutters):
    """``a`` minus every mesh of ``cutters``."""
    cutters = [c for c in cutters if c is not None]
    if not cutters:
        return a.copy()
    return _run("difference", [a, _run("union", cutters) if len(cutters) > 1 else cutters[0]])


def union(meshes):
    return _run("union", list(meshes))


def intersection(a, b):
    return _run("intersection", [a, b])
