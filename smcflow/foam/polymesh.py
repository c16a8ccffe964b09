"""The OpenFOAM polyMesh of a plane mesh (:class:`smcflow.plane.PlaneMesh`), written from Python.

The mesh is one cell thick along z (``depth``), with the patches ``walls`` (the mould's side walls,
type ``wall``) and ``frontAndBack`` (the platens, type ``empty``: the flow is gap-averaged). Faces
follow OpenFOAM's ordering: internal faces sorted by owner then neighbour, normals from owner to
neighbour, boundary faces outwards, grouped by patch. SI units.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from smcflow.foam.dictionary import foam_header
from smcflow.plane.mesh import PlaneMesh

__all__ = ["write_polymesh"]


def _faces(mesh: PlaneMesh):
    """Faces (4 point labels), owners, neighbours and patch sizes in OpenFOAM order."""
    nx, ny = mesh.nx, mesh.ny
    m = mesh.mask
    cid = mesh.cell_index
    npx = nx + 1

    def pid(i, j, k):  # point label of grid vertex (i, j) on layer k (0: z=0, 1: z=depth)
        return k * (npx * (ny + 1)) + j * npx + i

    # internal x-faces between (i, j) and (i+1, j): plane x = x0 + (i+1) dx, normal +x
    jx, ix = np.nonzero(m[:, :-1] & m[:, 1:])
    fx = np.column_stack([pid(ix + 1, jx, 0), pid(ix + 1, jx + 1, 0), pid(ix + 1, jx + 1, 1), pid(ix + 1, jx, 1)])
    ox, nbx = cid[jx, ix], cid[jx, ix + 1]
    # internal y-faces between (i, j) and (i, j+1): plane y = y0 + (j+1) dx, normal +y
    jy, iy = np.nonzero(m[:-1, :] & m[1:, :])
    fy = np.column_stack([pid(iy, jy + 1, 0), pid(iy, jy + 1, 1), pid(iy + 1, jy + 1, 1), pid(iy + 1, jy + 1, 0)])
    oy, nby = cid[jy, iy], cid[jy + 1, iy]
    f_int = np.vstack([fx, fy])
    own = np.concatenate([ox, oy])
    nei = np.concatenate([nbx, nby])
    order = np.lexsort((nei, own))
    f_int, own, nei = f_int[order], own[order], nei[order]

    # wall faces: a kept cell next to a removed cell or the bounding box, outward normals
    pad = np.zeros((ny + 2, nx + 2), bool)
    pad[1:-1, 1:-1] = m
    walls, wown = [], []
    # -x side of (i, j): plane x = x0 + i dx, normal -x
    j, i = np.nonzero(m & ~pad[1:-1, :-2])
    walls.append(np.column_stack([pid(i, j, 0), pid(i, j, 1), pid(i, j + 1, 1), pid(i, j + 1, 0)]))
    wown.append(cid[j, i])
    # +x side
    j, i = np.nonzero(m & ~pad[1:-1, 2:])
    walls.append(np.column_stack([pid(i + 1, j, 0), pid(i + 1, j + 1, 0), pid(i + 1, j + 1, 1), pid(i + 1, j, 1)]))
    wown.append(cid[j, i])
    # -y side: normal -y
    j, i = np.nonzero(m & ~pad[:-2, 1:-1])
    walls.append(np.column_stack([pid(i, j, 0), pid(i + 1, j, 0), pid(i + 1, j, 1), pid(i, j, 1)]))
    wown.append(cid[j, i])
    # +y side
    j, i = np.nonzero(m & ~pad[2:, 1:-1])
    walls.append(np.column_stack([pid(i, j + 1, 0), pid(i, j + 1, 1), pid(i + 1, j + 1, 1), pid(i + 1, j + 1, 0)]))
    wown.append(cid[j, i])
    f_wall = np.vstack(walls)
    o_wall = np.concatenate(wown)

    # front (z = 0, normal -z) and back (z = depth, normal +z) faces of every cell
    j, i = np.nonzero(m)
    c = cid[j, i]
    f_front = np.column_stack([pid(i, j, 0), pid(i, j + 1, 0), pid(i + 1, j + 1, 0), pid(i + 1, j, 0)])
    f_back = np.column_stack([pid(i, j, 1), pid(i + 1, j, 1), pid(i + 1, j + 1, 1), pid(i, j + 1, 1)])
    f_fb = np.vstack([f_front, f_back])
    o_fb = np.concatenate([c, c])

    faces = np.vstack([f_int, f_wall, f_fb])
    owner = np.concatenate([own, o_wall, o_fb])
    return faces, owner, nei, len(f_int), len(f_wall), len(f_fb)


def write_polymesh(mesh: PlaneMesh, case_dir: str | Path) -> Path:
    """Write ``constant/polyMesh`` (points, faces, owner, neighbour, boundary) of a plane mesh.

    Unused grid vertices are dropped and the point labels compacted.

    Parameters
    ----------
    mesh : PlaneMesh
        The mesh.
    case_dir : str or Path
        OpenFOAM case folder.

    Returns
    -------
    Path
        The ``constant/polyMesh`` folder.
    """
    faces, owner, nei, n_int, n_wall, n_fb = _faces(mesh)
    used, faces_c = np.unique(faces, return_inverse=True)
    faces_c = faces_c.reshape(faces.shape)
    npx, npy = mesh.nx + 1, mesh.ny + 1
    k, rem = np.divmod(used, npx * npy)
    j, i = np.divmod(rem, npx)
    pts = np.column_stack([mesh.x0 + i * mesh.dx, mesh.y0 + j * mesh.dx, k * mesh.depth])

    d = Path(case_dir) / "constant" / "polyMesh"
    d.mkdir(parents=True, exist_ok=True)
    n_cells = mesh.n_cells
    note = f"nPoints:{len(pts)} nCells:{n_cells} nFaces:{len(faces)} nInternalFaces:{n_int}"

    def write_list(name: str, cls: str, body: str, count: int):
        (d / name).write_text(foam_header(cls, name, "constant/polyMesh", note) + f"{count}\n(\n" + body + ")\n")

    write_list("points", "vectorField",
               "".join(f"({x:.12g} {y:.12g} {z:.12g})\n" for x, y, z in pts), len(pts))
    write_list("faces", "faceList",
               "".join(f"4({a} {b} {c} {e})\n" for a, b, c, e in faces_c), len(faces_c))
    write_list("owner", "labelList", "\n".join(map(str, owner)) + "\n", len(owner))
    write_list("neighbour", "labelList", "\n".join(map(str, nei)) + ("\n" if len(nei) else ""), len(nei))
    (d / "boundary").write_text(
        foam_header("polyBoundaryMesh", "boundary", "constant/polyMesh")
        + "2\n(\n"
        + f"    walls\n    {{\n        type            wall;\n        inGroups        List<word> 1(wall);\n"
          f"        nFaces          {n_wall};\n        startFace       {n_int};\n    }}\n"
        + f"    frontAndBack\n    {{\n        type            empty;\n        inGroups        List<word> 1(empty);\n"
          f"        nFaces          {n_fb};\n        startFace       {n_int + n_wall};\n    }}\n"
        + ")\n")
    return d
