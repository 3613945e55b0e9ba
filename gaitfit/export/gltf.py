"""glTF 2.0 binary (.glb) of the avatar: the humanoid of gaitfit.export.humanoid as a skin,
a thin box per bone skinned to it (so viewers show a body), and one animation.

glTF's own conventions: metres, Y up, the asset's front facing +Z (the runner runs along
+Z), X the runner's left. Nodes: one per joint, named as in the BVH, plus a leaf node per
end site (HeadTop_End, RightToe_End, RightHeel_End, ...), every one a joint of the skin.
Animation: the root node's translation and every joint's rotation (unit quaternions),
LINEAR, one key per rendered frame at t = frame / fps. Written with pygltflib.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from gaitfit.errors import InputError
from gaitfit.atomic import write_atomic
from gaitfit.export.humanoid import HumanoidAnimation

BONE_BOX_HALF_WIDTH_M = 0.02     # half thickness of each bone's box
_FLOAT, _UINT, _UBYTE = 5126, 5125, 5121   # glTF component types
_DTYPES = {_FLOAT: np.float32, _UINT: np.uint32, _UBYTE: np.uint8}
_ARRAY, _ELEMENTS = 34962, 34963  # bufferView targets


class _Blob:
    """One binary buffer; each add() becomes a 4-byte-aligned bufferView and an accessor."""

    def __init__(self, gltf):
        self.gltf, self.data = gltf, bytearray()

    def add(self, array, kind: str, *, component=_FLOAT, target=None, minmax=False) -> int:
        import pygltflib as g

        arr = np.ascontiguousarray(array, dtype=_DTYPES[component])
        self.data += b"\0" * (-len(self.data) % 4)
        view = g.BufferView(buffer=0, byteOffset=len(self.data), byteLength=arr.nbytes, target=target)
        self.data += arr.tobytes()
        self.gltf.bufferViews.append(view)
        flat = arr.reshape(arr.shape[0], -1)
        acc = g.Accessor(bufferView=len(self.gltf.bufferViews) - 1, componentType=component, count=arr.shape[0],
                         type=kind, min=flat.min(0).tolist() if minmax else None,
                         max=flat.max(0).tolist() if minmax else None)
        self.gltf.accessors.append(acc)
        return len(self.gltf.accessors) - 1


def _rest_world(anim: HumanoidAnimation, nodes_parent, nodes_offset) -> np.ndarray:
    pos = np.zeros((len(nodes_offset), 3))
    for i, (p, off) in enumerate(zip(nodes_parent, nodes_offset)):
        pos[i] = off if p is None else pos[p] + off
    return pos


def _box(a, b, half: float):
    """8 corners and 12 triangles of a box of square section around the segment a-b."""
    d = b - a
    n = np.linalg.norm(d)
    u = np.cross(d, [1.0, 0, 0] if abs(d[0]) < 0.9 * n else [0, 1.0, 0])
    u *= half / np.linalg.norm(u)
    w = np.cross(d, u) * (half / n)
    corners = np.array([p + su * u + sw * w for p in (a, b) for su, sw in ((-1, -1), (1, -1), (1, 1), (-1, 1))])
    quads = [(0, 1, 2, 3), (7, 6, 5, 4), (0, 4, 5, 1), (1, 5, 6, 2), (2, 6, 7, 3), (3, 7, 4, 0)]
    return corners, np.array([t for q in quads for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3]))])


def _bone_mesh(rest, parents, half):
    """A box from each joint to each of its children, skinned rigidly to the joint."""
    verts, tris, joints = [], [], []
    for child, p in enumerate(parents):
        if p is None or np.linalg.norm(rest[child] - rest[p]) < 1e-9:
            continue
        c, t = _box(rest[p], rest[child], half)
        tris.append(t + 8 * len(verts))
        verts.append(c)
        joints.append(np.full(8, p))
    return np.concatenate(verts), np.concatenate(tris).reshape(-1), np.concatenate(joints)


def build_gltf(anim: HumanoidAnimation):
    """A pygltflib.GLTF2 of the animation (binary blob set)."""
    import pygltflib as g
    from scipy.spatial.transform import Rotation

    if anim.options.units != "m":
        raise InputError(f"glTF's unit is the metre (glTF 2.0 spec); units = {anim.options.units!r} applies to BVH only")
    J = len(anim.names)
    ends = sorted(anim.end_offsets.items())
    names = list(anim.names) + [name for _, (name, _) in ends]
    parents = list(anim.parents) + [j for j, _ in ends]
    offsets = np.concatenate([anim.offsets, np.array([off for _, (_, off) in ends]).reshape(-1, 3)])
    gltf = g.GLTF2(asset=g.Asset(version="2.0", generator="gaitfit"), scene=0)
    blob = _Blob(gltf)
    root_t = anim.root_position[0] + offsets[0]
    for i, (name, off) in enumerate(zip(names, offsets)):
        kids = [k for k, p in enumerate(parents) if p == i]
        gltf.nodes.append(g.Node(name=name, translation=(root_t if i == 0 else off).tolist(), children=kids or None))
    rest = _rest_world(anim, parents, offsets)
    verts, tris, vjoint = _bone_mesh(rest, parents, BONE_BOX_HALF_WIDTH_M)
    ibm = np.tile(np.eye(4), (len(names), 1, 1))
    ibm[:, 3, :3] = -rest                      # column-major: translation in the last column
    skin_joints = np.zeros((len(verts), 4), dtype=np.uint8)
    skin_joints[:, 0] = vjoint
    prim = g.Primitive(attributes=g.Attributes(
        POSITION=blob.add(verts, "VEC3", target=_ARRAY, minmax=True),
        JOINTS_0=blob.add(skin_joints, "VEC4", component=_UBYTE, target=_ARRAY),
        WEIGHTS_0=blob.add(np.tile([1.0, 0, 0, 0], (len(verts), 1)), "VEC4", target=_ARRAY)),
        indices=blob.add(tris, "SCALAR", component=_UINT, target=_ELEMENTS), mode=4)
    gltf.meshes.append(g.Mesh(name="bones", primitives=[prim]))
    gltf.skins.append(g.Skin(name="humanoid", joints=list(range(len(names))), skeleton=0,
                             inverseBindMatrices=blob.add(ibm.reshape(-1, 16), "MAT4")))
    gltf.nodes.append(g.Node(name="runner", mesh=0, skin=0))
    gltf.scenes.append(g.Scene(name="gaitfit", nodes=[0, len(names)]))
    times = blob.add((np.arange(anim.n_frames) / anim.fps)[:, None], "SCALAR", minmax=True)
    channels, samplers = [], []
    outputs = [("translation", 0, anim.root_position + offsets[0], "VEC3")]
    for j in range(J):
        q = Rotation.from_matrix(anim.local_rotation[:, j]).as_quat()     # x, y, z, w
        outputs.append(("rotation", j, _continuous(q), "VEC4"))
    for path, node, values, kind in outputs:
        samplers.append(g.AnimationSampler(input=times, output=blob.add(values, kind), interpolation="LINEAR"))
        channels.append(g.AnimationChannel(sampler=len(samplers) - 1, target=g.AnimationChannelTarget(node=node, path=path)))
    gltf.animations.append(g.Animation(name="run", channels=channels, samplers=samplers))
    gltf.buffers.append(g.Buffer(byteLength=len(blob.data)))
    gltf.set_binary_blob(bytes(blob.data))
    return gltf


def _continuous(q: np.ndarray) -> np.ndarray:
    """Flip quaternion signs so consecutive keys are on the same hemisphere (shortest interpolation)."""
    q = q.copy()
    for i in range(1, len(q)):
        if np.dot(q[i], q[i - 1]) < 0:
            q[i] = -q[i]
    return q


def save_glb(path, anim: HumanoidAnimation) -> Path:
    """Write a humanoid animation as a .glb, atomically."""
    if anim.n_frames < 1:
        raise InputError(f"{path}: no frames to write (is the pulse log empty?)")
    return write_atomic(path, b"".join(build_gltf(anim).save_to_bytes()))
