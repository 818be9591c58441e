"""A curve object as the pelvis path: its evaluated shape (Bezier, NURBS or poly splines, with
modifiers and the object transform) in world space, turned into the contract trajectory in
the armature's motion frame (the frame action_io plays motions in)."""
import numpy as np

from ..core import quat as Q
from ..core.errors import MotionError
from .armature import rest_frames, smpl_bone_map

MIN_LENGTH = 1e-3       # metres: a shorter curve is a point, not a path


def world_polyline(context, curve_obj):
    """(N, 3) world points along the evaluated curve from its first point; MotionError if the
    curve is not a usable path."""
    if curve_obj is None or curve_obj.type != 'CURVE':
        raise MotionError(f"'{getattr(curve_obj, 'name', curve_obj)}' is not a curve object")
    depsgraph = context.evaluated_depsgraph_get()
    evaluated = curve_obj.evaluated_get(depsgraph)
    mesh = evaluated.to_mesh()
    try:
        if mesh is None or len(mesh.vertices) == 0:
            raise MotionError(f"curve '{curve_obj.name}' has no points")
        if len(mesh.polygons):
            raise MotionError(f"curve '{curve_obj.name}' is beveled or extruded: a path needs "
                              "Bevel Depth and Extrude at 0")
        co = np.empty(len(mesh.vertices) * 3)
        mesh.vertices.foreach_get("co", co)
        co = co.reshape(-1, 3)
        edges = np.empty(len(mesh.edges) * 2, dtype=np.int64)
        mesh.edges.foreach_get("vertices", edges)
        order = _chain(edges.reshape(-1, 2), len(co))
    finally:
        evaluated.to_mesh_clear()
    m = np.array(curve_obj.matrix_world)
    pts = co[order] @ m[:3, :3].T + m[:3, 3]
    if len(pts) < 2:
        raise MotionError(f"curve '{curve_obj.name}' has one point: a path needs two or more")
    if np.linalg.norm(np.diff(pts, axis=0), axis=-1).sum() < MIN_LENGTH:
        raise MotionError(f"curve '{curve_obj.name}' has zero length")
    return pts


def _chain(edges, n):
    """Vertex order of the first spline: from vertex 0 along its edges. Curves evaluate to
    vertices in spline order, so from vertex 0 the next one is its lowest-numbered neighbour;
    a closed spline comes back to its start, which is repeated at the end."""
    nbrs = [[] for _ in range(n)]
    for a, b in edges:
        nbrs[a].append(int(b))
        nbrs[b].append(int(a))
    order, seen, prev, v = [0], {0}, None, 0
    while True:
        options = sorted(u for u in nbrs[v] if u != prev)
        if not options:
            break
        u = options[0]
        if u in seen:
            if u == 0 and len(order) > 2:
                order.append(0)
            break
        order.append(u)
        seen.add(u)
        prev, v = v, u
    return np.array(order)


def trajectory(context, curve_obj, armature, facing="PATH", angle=0.0):
    """The contract trajectory dict (CONTRACT.md section 5) of `curve_obj` for `armature`:
    world points taken into the armature object's frame, its contract axes and metres (so
    the pelvis lands on the curve in world space, whatever the object's transform)."""
    pts = world_polyline(context, curve_obj)
    inv = np.linalg.inv(np.array(armature.matrix_world))
    local = pts @ inv[:3, :3].T + inv[:3, 3]
    C, _, _, scale = rest_frames(armature, smpl_bone_map(armature))
    contract = Q.rotate(Q.conj(C)[None], local) * scale
    face = {"PATH": "path", "FIXED": "fixed"}.get(facing, float(np.degrees(angle)))
    return {"points": contract[:, :2].tolist(), "facing": face}
