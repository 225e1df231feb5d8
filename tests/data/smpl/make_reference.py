"""Writes a toy SMPL-layout model and reference skinning results for tests/motion/smpl_body_test.

toy_smpl.npz is not SMPL: random vertices, blend shapes, regressor and weights in SMPL's file layout
(24 joints, posedirs (V, 3, 207)), so the test exercises every term of the skinning formula.
lbs_reference.npz holds random poses, root positions and the vertices computed here with NumPy
and SciPy, following smplx's lbs() with betas = 0 and the pelvis moved to the root position.
Run with Debian's python3 (numpy, scipy): python3 make_reference.py
"""
import numpy as np
from scipy.spatial.transform import Rotation

PARENTS = [-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19, 20, 21]
V, F, N = 40, 60, 6
rng = np.random.default_rng(7)

v_template = rng.normal(0, 0.3, (V, 3)).astype(np.float32)
posedirs = rng.normal(0, 0.01, (V, 3, 207)).astype(np.float32)
regressor = rng.random((24, V)) ** 4
regressor = (regressor / regressor.sum(1, keepdims=True)).astype(np.float32)
weights = rng.random((V, 24)) ** 6
weights = (weights / weights.sum(1, keepdims=True)).astype(np.float32)
faces = rng.integers(0, V, (F, 3)).astype(np.uint32)
kintree = np.array([[4294967295] + PARENTS[1:], list(range(24))], dtype=np.int64)
np.savez("toy_smpl.npz", v_template=v_template, posedirs=posedirs, J_regressor=regressor, weights=weights,
         f=faces, kintree_table=kintree, shapedirs=np.zeros((V, 3, 10), np.float32))

poses = rng.normal(0, 0.6, (N, 24, 3))
trans = rng.normal(0, 1.0, (N, 3))


def skin(pose, root):
    vt, pd, jr, w = (a.astype(np.float64) for a in (v_template, posedirs, regressor, weights))
    joints = jr @ vt
    rot = Rotation.from_rotvec(pose).as_matrix()  # (24, 3, 3)
    feature = (rot[1:] - np.eye(3)).reshape(-1)
    posed = vt + np.einsum("vkp,p->vk", pd, feature)
    world = np.zeros((24, 4, 4))
    for j in range(24):
        local = np.eye(4)
        local[:3, :3] = rot[j]
        local[:3, 3] = joints[j] - (joints[PARENTS[j]] if j else 0)
        world[j] = local if j == 0 else world[PARENTS[j]] @ local
    relative = world.copy()
    relative[:, :3, 3] -= np.einsum("jab,jb->ja", world[:, :3, :3], joints)
    blended = np.einsum("vj,jab->vab", w, relative)
    homogeneous = np.concatenate([posed, np.ones((V, 1))], 1)
    vertices = np.einsum("vab,vb->va", blended, homogeneous)[:, :3]
    return vertices - joints[0] + root


vertices = np.stack([skin(p, t) for p, t in zip(poses, trans)])
np.savez("lbs_reference.npz", poses=poses, trans=trans, vertices=vertices)
