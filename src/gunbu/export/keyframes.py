"""Animation keyframes for scene.glb: continuous quaternions, keyframe reduction and SHORT quaternions.

Joint rotations are written as normalized SHORT quaternions (allowed for rotation outputs by glTF
2.0, "animation.sampler"), half the bytes of floats; each channel keeps only the frames it needs —
per block of 8 frames the sparsest even key spacing whose interpolation stays within the tolerance
of every baked frame.
"""

from __future__ import annotations

import numpy as np

_SHORT_MAX = 32767
# Keyframe reduction: blocks of KEY_BLOCK frames, key spacings tried from the sparsest (8 measured
# smallest on a 4-minute show: 5.6 MB against 6.2 MB for 16 and 7.1 MB for 32).
KEY_BLOCK = 8
KEY_STEPS = (8, 4, 2)


def continuous_quaternions(q: np.ndarray) -> np.ndarray:
    """Flip signs along the first axis (time) so consecutive quaternions lie in one hemisphere."""
    q = np.array(q, dtype=float, copy=True)
    dots = np.einsum("t...i,t...i->t...", q[1:], q[:-1])
    flips = np.cumprod(np.where(dots < 0, -1.0, 1.0), axis=0)
    q[1:] *= flips[..., None]
    return q


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Dot products over the first (component) axis."""
    out = a[0] * b[0]
    for k in range(1, a.shape[0]):
        out += a[k] * b[k]
    return out


def reduce_keyframes(values: np.ndarray, rotation: bool, tolerance: float) -> np.ndarray:
    """Which frames each channel keeps: a (C, F) boolean mask for ``values`` (F, C, D).

    Per block of ``KEY_BLOCK`` frames and per channel, the sparsest spacing in ``KEY_STEPS`` whose
    linear interpolation reproduces every frame of the block within ``tolerance`` (radians, for
    rotations: the angle to the renormalised blend of the two keys, which is the glTF slerp to
    < 0.01° at these spacings; metres otherwise); every frame when none does. The first and last
    frames always stay.
    """
    n_frames, n_channels = values.shape[0], values.shape[1]
    block = KEY_BLOCK
    n_blocks = max(1, -(-(n_frames - 1) // block))
    values = np.asarray(values, dtype=np.float32)
    padded = np.concatenate([values, np.repeat(values[-1:], n_blocks * block + 1 - n_frames, axis=0)])
    # Component-major (D, frames, C), blocks as views: the dot products below are then a few whole-array
    # multiply-adds instead of einsums over a length-4 axis and gathers, which were most of the time.
    comps = np.ascontiguousarray(padded.transpose(2, 0, 1))
    n_comps = comps.shape[0]
    main = comps[:, : n_blocks * block].reshape(n_comps, n_blocks, block, n_channels)  # (D, B, 8, C)
    ends = comps[:, block::block]  # (D, B, C): each block's closing frame, the next one's first
    chosen = np.ones((n_blocks, n_channels), dtype=int)
    cos2 = np.float32(np.cos(tolerance / 2) ** 2)
    tol2 = np.float32(tolerance * tolerance)
    for step in KEY_STEPS:
        n_keys = block // step
        a = main[:, :, ::step]  # (D, B, K, C): the key opening each span
        b = np.concatenate([main[:, :, step::step], ends[:, :, None]], axis=2)  # the key closing it
        # Frames on a key are reproduced exactly: test the ones between keys, (D, B, K, step - 1, C).
        target = main.reshape(n_comps, n_blocks, n_keys, step, n_channels)[:, :, :, 1:]
        w = (np.arange(1, step) / step).astype(np.float32)[:, None]
        if rotation:
            # Same hemisphere; then |<blend, q>| / |blend| >= cos(tol / 2), squared to skip the roots.
            b = np.where(_dot(a, b) < 0, -b, b)
            blend = a[:, :, :, None] + w * (b - a)[:, :, :, None]
            dot = _dot(blend, target)
            ok = dot * dot >= cos2 * _dot(blend, blend)
        else:
            diff = a[:, :, :, None] + w * (b - a)[:, :, :, None] - target
            ok = _dot(diff, diff) <= tol2
        fits = ok.all(axis=(1, 2)) & (chosen == 1)
        chosen[fits] = step
    keep = np.zeros((n_channels, n_blocks * block + 1), dtype=bool)
    for step in (*KEY_STEPS, 1):
        bl, c = np.nonzero(chosen == step)
        frames = bl[:, None] * block + np.arange(0, block + 1, step)[None, :]
        keep[np.repeat(c, frames.shape[1]), frames.reshape(-1)] = True
    keep = keep[:, :n_frames]
    keep[:, [0, n_frames - 1]] = True
    return keep


# One joint's rotation track: (rest quaternion (4,), None) for a joint that does not move, else (the
# frames kept (F,), their SHORT quaternions (kept, 4)).
Track = tuple[np.ndarray, np.ndarray | None]


def rotation_tracks(
    rotations: np.ndarray,
    still: float,
    tolerance: float,
    cache: dict[int, Track] | None = None,
    shared: frozenset[int] = frozenset(),
) -> list[Track]:
    """Every joint's track of one dancer's local rotations (F, J, 4): still when no component moves
    ``still`` from the first frame, else its keyframes within ``tolerance`` (radians). ``cache`` holds
    the tracks of the joints ``shared`` of a dancer dancing the same rotations there (the same pose
    but for the legs the foot lock solved): they are taken from it, or put in it."""
    n_joints = rotations.shape[1]
    out: list[Track | None] = [None] * n_joints
    todo = [j for j in range(n_joints) if cache is None or j not in cache]
    if todo:
        q = continuous_quaternions(rotations[:, todo])
        # Largest change of any component over the show, per joint (reduced over time first: 4x faster).
        moving = np.nonzero(np.abs(q - q[0]).max(axis=0).max(axis=1) >= still)[0]
        for i, j in enumerate(todo):
            out[j] = (q[0, i] / np.linalg.norm(q[0, i]), None)
        if moving.size:
            keep = reduce_keyframes(q[:, moving], rotation=True, tolerance=tolerance)
            for r, i in enumerate(moving.tolist()):
                out[todo[i]] = (keep[r], quantize_quaternions(q[keep[r], i]))
    tracks: list[Track] = []
    for j, t in enumerate(out):
        if t is None:
            assert cache is not None  # only a cached joint is left out above
            t = cache[j]
        elif cache is not None and j in shared:
            cache[j] = t
        tracks.append(t)
    return tracks


def quantize_quaternions(q: np.ndarray) -> np.ndarray:
    """Unit quaternions as normalized signed shorts (glTF: f = max(c / 32767, -1))."""
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return np.round(q * _SHORT_MAX).astype(np.int16)
