"""BVH reading and writing: channel conventions, our round trip, and one-line errors for bad files."""

from __future__ import annotations

import os

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from gunbu.errors import InputError
from gunbu.motion import bvh
from gunbu.motion.skeleton import SKELETON

CHAIN = """HIERARCHY
ROOT base
{{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition {root_order}
  JOINT mid
  {{
    OFFSET 1 0 0
    CHANNELS 3 {mid_order}
    JOINT tip
    {{
      OFFSET 0 1 0
      CHANNELS 3 Zrotation Xrotation Yrotation
      End Site
      {{
        OFFSET 0 0 2
      }}
    }}
  }}
}}
MOTION
Frames: {n}
Frame Time: 0.04
{rows}
"""


def chain(
    rows: list[list[float]],
    root_order: str = "Zrotation Yrotation Xrotation",
    mid_order: str = "Zrotation Xrotation Yrotation",
) -> str:
    return CHAIN.format(
        root_order=root_order,
        mid_order=mid_order,
        n=len(rows),
        rows="\n".join(" ".join(str(v) for v in r) for r in rows),
    )


def test_hierarchy_is_read_as_arrays():
    skel, motion = bvh.parse_bvh(chain([[0] * 12, [1] * 12]))
    assert skel.names == ("base", "mid", "tip")
    assert skel.parents.tolist() == [-1, 0, 1]
    assert skel.channels[0][:3] == ("Xposition", "Yposition", "Zposition")
    assert skel.channel_start.tolist() == [0, 6, 9]
    np.testing.assert_allclose(skel.end_offsets[2], [0, 0, 2])
    assert np.isnan(skel.end_offsets[0]).all()
    assert motion.shape == (2, 12)
    assert skel.fps == pytest.approx(25.0)


def test_rotation_channels_compose_intrinsically_in_listed_order():
    # mid lists "Zrotation Xrotation": R = Rz(90)·Rx(90). The tip's offset (0,1,0) goes to +z under
    # that composition and to -x under the reversed (extrinsic) one.
    skel, motion = bvh.parse_bvh(chain([[0, 0, 0, 0, 0, 0, 90, 90, 0, 0, 0, 0]]))
    pos, _, _ = bvh.forward_kinematics(skel, motion)
    np.testing.assert_allclose(pos[0, 2] - pos[0, 1], [0, 0, 1], atol=1e-9)


def test_each_joint_keeps_its_own_channel_order():
    angles = Rotation.from_euler("ZXY", [30, -40, 70], degrees=True)
    zyx = angles.as_euler("ZYX", degrees=True)
    a, _ = bvh.parse_bvh(chain([[0] * 6 + [30, -40, 70] + [0] * 3]))
    b, _ = bvh.parse_bvh(chain([[0] * 6 + list(zyx) + [0] * 3], mid_order="Zrotation Yrotation Xrotation"))
    qa = bvh.local_rotations(a, np.array([[0] * 6 + [30, -40, 70] + [0] * 3], float))[0, 1]
    qb = bvh.local_rotations(b, np.array([[0] * 6 + list(zyx) + [0] * 3], float))[0, 1]
    assert abs(np.dot(qa, qb)) == pytest.approx(1.0)


def test_root_position_channels_move_the_whole_body_and_end_sites_follow():
    skel, motion = bvh.parse_bvh(chain([[5, 6, 7, 0, 0, 0, 0, 0, 0, 0, 0, 0]]))
    pos, _, ends = bvh.forward_kinematics(skel, motion)
    np.testing.assert_allclose(pos[0], [[5, 6, 7], [6, 6, 7], [6, 7, 7]])
    np.testing.assert_allclose(ends[0, 2], [6, 7, 9])


def test_position_channels_of_a_child_replace_its_offset():
    text = chain([[0] * 12]).replace(
        "    CHANNELS 3 Zrotation Xrotation Yrotation\n    JOINT tip",
        "    CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n    JOINT tip",
    )
    text = text.replace(
        "Frames: 1\nFrame Time: 0.04\n" + " ".join(["0"] * 12),
        "Frames: 1\nFrame Time: 0.04\n" + " ".join(["0"] * 6 + ["3", "0", "0"] + ["0"] * 6),
    )
    skel, motion = bvh.parse_bvh(text)
    pos, _, _ = bvh.forward_kinematics(skel, motion)
    np.testing.assert_allclose(pos[0, 1], [3, 0, 0])


def test_windows_line_endings_and_tabs_read_the_same():
    text = chain([[1, 2, 3, 10, 20, 30, 40, 50, 60, 5, 6, 7], [0] * 12])
    a, ma = bvh.parse_bvh(text)
    b, mb = bvh.parse_bvh(text.replace("\n", "\r\n").replace("  ", "\t").replace(" ", "\t"))
    assert a.names == b.names
    np.testing.assert_array_equal(ma, mb)


def _random_motion(seed: int, n_frames: int = 5) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    rot = Rotation.random(n_frames * SKELETON.n_joints, random_state=seed).as_quat()
    root = rng.normal(0, 1, (n_frames, 3)) + [0, 1, 0]
    return root, rot.reshape(n_frames, SKELETON.n_joints, 4)


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), fps=st.sampled_from([24.0, 30.0, 60.0, 120.0]))
def test_our_bvh_reimports_to_the_same_motion(tmp_path_factory, seed, fps):
    root, rot = _random_motion(seed)
    path = tmp_path_factory.mktemp("bvh") / "dancer.bvh"
    bvh.write_bvh(path, SKELETON, root, rot, fps)
    skel, motion = bvh.read_bvh(path)
    assert skel.names[0] == "hips"
    assert skel.fps == pytest.approx(fps, rel=1e-5)
    pos, _, _ = bvh.forward_kinematics(skel, motion)
    order = [skel.index(n) for n in SKELETON.joint_names]
    np.testing.assert_allclose(pos[:, order] / 100.0, SKELETON.fk(root, rot), atol=1e-6)
    back = bvh.local_rotations(skel, motion)[:, order]
    dots = np.abs(np.einsum("tjk,tjk->tj", back, rot))
    assert dots.min() > 1 - 1e-9


def test_a_skeleton_listed_breadth_first_is_written_depth_first_and_reads_back(tmp_path):
    from types import SimpleNamespace

    depth = np.zeros(SKELETON.n_joints, dtype=int)
    for j in range(1, SKELETON.n_joints):
        depth[j] = depth[SKELETON.parents[j]] + 1
    order = sorted(range(SKELETON.n_joints), key=lambda j: (depth[j], j))  # breadth first
    where = {old: new for new, old in enumerate(order)}
    rig = SimpleNamespace(
        joint_names=tuple(SKELETON.joint_names[j] for j in order),
        parents=np.array([where.get(int(SKELETON.parents[j]), -1) for j in order]),
        offsets_m=SKELETON.offsets_m[order],
    )
    root, rot = _random_motion(3)
    bvh.write_bvh(tmp_path / "bfs.bvh", rig, root, rot[:, order], 30.0)
    skel, motion = bvh.read_bvh(tmp_path / "bfs.bvh")
    pos, _, _ = bvh.forward_kinematics(skel, motion)
    back = [skel.index(n) for n in SKELETON.joint_names]
    np.testing.assert_allclose(pos[:, back] / 100.0, SKELETON.fk(root, rot), atol=1e-6)


def test_writer_uses_centimetres_y_up_and_the_hips_as_root(tmp_path):
    root = np.array([[0.0, 0.95, 0.0], [0.1, 0.95, 0.0]])
    path = bvh.write_bvh(tmp_path / "a.bvh", SKELETON, root, SKELETON.identity_rotations(2), 30)
    skel, motion = bvh.read_bvh(path)
    assert skel.names[skel.parents.tolist().index(-1)] == "hips"
    np.testing.assert_allclose(motion[1, :3], [10.0, 95.0, 0.0])
    head = skel.index("head")
    assert skel.offsets[head, 1] == pytest.approx(100 * SKELETON.offsets_m[SKELETON.index("head"), 1])
    assert "Frame Time: 0.0333333" in path.read_text()


def _python_number(x: float, decimals: int) -> str:
    text = f"{x:.{decimals}f}"
    text = text.rstrip("0").rstrip(".") if "." in text else text
    return "0" if text == "-0" else text


@settings(max_examples=40, deadline=None)
@given(
    values=st.lists(st.floats(-1e5, 1e5, allow_nan=False), min_size=1, max_size=24),
    decimals=st.integers(0, 6),
    n_cols=st.integers(1, 4),
)
def test_numbers_are_written_as_python_formats_them_without_trailing_zeros(values, decimals, n_cols):
    arr = np.array(values[: len(values) // n_cols * n_cols] or values[:1] * n_cols).reshape(-1, n_cols)
    # Nudge values off exact rounding ties, where the two may legitimately round differently.
    scale = 10.0**decimals
    tie = np.isclose(np.abs(arr * scale) % 1.0, 0.5, atol=1e-3)
    arr = np.where(tie, arr + 0.25 / scale, arr)
    rows = bvh.format_numbers(arr, decimals).decode("ascii").split("\n")
    assert rows[-1] == ""
    want = [" ".join(_python_number(x, decimals) for x in row) for row in arr.tolist()]
    assert rows[:-1] == want


def test_two_decimals_keep_the_motion_within_hundredths_of_a_centimetre_and_degree(tmp_path):
    root, rot = _random_motion(5, n_frames=20)
    fine = bvh.read_bvh(bvh.write_bvh(tmp_path / "fine.bvh", SKELETON, root, rot, 30.0))[1]
    short = tmp_path / "short.bvh"
    coarse = bvh.read_bvh(bvh.write_bvh(short, SKELETON, root, rot, 30.0, decimals=2))[1]
    assert np.abs(coarse - fine).max() <= 0.005 + 1e-6
    assert short.stat().st_size < 0.7 * (tmp_path / "fine.bvh").stat().st_size


@pytest.mark.parametrize("decimals", [-1, 10, 2.5])
def test_writer_refuses_a_bad_number_of_decimals(tmp_path, decimals):
    root, rot = _random_motion(1)
    with pytest.raises(InputError, match="decimals"):
        bvh.write_bvh(tmp_path / "x.bvh", SKELETON, root, rot, 30, decimals=decimals)


# -- bad input -------------------------------------------------------------------------------------


def _assert_one_line_error(path, fragment: str) -> None:
    with pytest.raises(InputError) as e:
        bvh.read_bvh(path)
    msg = str(e.value)
    assert "\n" not in msg
    assert str(path) in msg
    assert fragment in msg


GOOD_ROW = "0 0 0 0 0 0 0 0 0 0 0 0"


@pytest.mark.parametrize(
    "broken, fragment",
    [
        (lambda t: t.split("MOTION")[0], "no MOTION"),
        (lambda t: t.replace(GOOD_ROW, "0 0 0 0 0 0 0 0 0 0 0", 1), "has 11 values"),
        (lambda t: t.replace(GOOD_ROW, "0 0 0 nan 0 0 0 0 0 0 0 0", 1), "NaN"),
        (lambda t: t.replace(GOOD_ROW, "0 0 0 zero 0 0 0 0 0 0 0 0", 1), "not a number"),
        (lambda t: t.replace("Frames: 2", "Frames: 0"), "zero frames"),
        (lambda t: t.replace("Frames: 2", "Frames: 3"), "3"),
        (
            lambda t: t.replace(
                "CHANNELS 3 Zrotation Xrotation Yrotation\n    JOINT",
                "CHANNELS 3 Zrotation Xrotation\n    JOINT",
            ),
            "CHANNELS",
        ),
        (lambda t: t.replace("Frame Time: 0.04", "Frame Time: -1"), "Frame Time"),
        (lambda t: t.replace("HIERARCHY", "HIERARCHIE"), "HIERARCHY"),
        (lambda t: t.replace("  }\n}\nMOTION", "MOTION"), "unbalanced"),
    ],
)
def test_malformed_bvh_gives_one_line_error_naming_the_file(tmp_path, broken, fragment):
    path = tmp_path / "bad take.bvh"
    path.write_text(broken(chain([[0] * 12, [0] * 12])))
    _assert_one_line_error(path, fragment)


def test_rows_with_too_few_values_are_refused_even_if_the_total_matches(tmp_path):
    text = chain([[0] * 12, [0] * 12]).replace(f"{GOOD_ROW}\n{GOOD_ROW}", "0 " * 11 + "\n" + "0 " * 13)
    path = tmp_path / "uneven.bvh"
    path.write_text(text)
    _assert_one_line_error(path, "MOTION")


def test_a_1_gb_file_is_refused_before_reading(tmp_path):
    path = tmp_path / "huge.bvh"
    with open(path, "wb") as f:  # sparse: costs no disk, but its size is 1 GiB
        f.truncate(2**30)
    _assert_one_line_error(path, "MiB")


def test_binary_and_missing_files_are_refused(tmp_path):
    path = tmp_path / "noise.bvh"
    path.write_bytes(os.urandom(2000) + b"\0")
    _assert_one_line_error(path, "not a BVH")
    _assert_one_line_error(tmp_path / "absent.bvh", "no such")


def test_writer_refuses_nan_motion(tmp_path):
    root, rot = _random_motion(1)
    root[2, 1] = np.nan
    with pytest.raises(InputError, match="NaN"):
        bvh.write_bvh(tmp_path / "x.bvh", SKELETON, root, rot, 30)
    assert not (tmp_path / "x.bvh").exists()


# -- limits (issue 17): refused from the header, before the work; parsing linear in the file ------


def _nested(n_joints: int) -> str:
    """A chain of ``n_joints`` joints, each inside the one before it, and one frame."""
    head = ["HIERARCHY", "ROOT j0", "{", "OFFSET 0 0 0", "CHANNELS 3 Zrotation Xrotation Yrotation"]
    for k in range(1, n_joints):
        head += [f"JOINT j{k}", "{", "OFFSET 0 1 0"]
    head += ["}"] * n_joints
    return "\n".join([*head, "MOTION", "Frames: 1", "Frame Time: 0.04", "0 0 0", ""])


def _flat(n_joints: int) -> str:
    """A root with ``n_joints - 1`` children side by side (no nesting), and one frame."""
    head = ["HIERARCHY", "ROOT j0", "{", "OFFSET 0 0 0", "CHANNELS 3 Zrotation Xrotation Yrotation"]
    for k in range(1, n_joints):
        head += [f"JOINT j{k}", "{", "OFFSET 0 1 0", "}"]
    return "\n".join([*head, "}", "MOTION", "Frames: 1", "Frame Time: 0.04", "0 0 0", ""])


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        (_nested(100_000), "nested more than"),
        (_nested(bvh.MAX_BVH_DEPTH + 2), f"nested more than {bvh.MAX_BVH_DEPTH} deep"),
        (_flat(bvh.MAX_BVH_JOINTS + 1), "more than 1000 joints"),
        (chain([[0] * 12]).replace("Frames: 1", "Frames: 200000"), "200000 frames"),
        (chain([[0] * 12]).replace("Frames: 1", "Frames: 40000"), "(27 minutes)"),
        (chain([[0] * 12]).replace("Frame Time: 0.04", "Frame Time: 1e9"), "Frame Time must be from"),
        (chain([[0] * 12]).replace("Frame Time: 0.04", "Frame Time: 1e-9"), "Frame Time must be from"),
    ],
    ids=[
        "100,000 nested joints",
        "too deep",
        "too many joints",
        "200,000 frames",
        "27 minutes",
        "1e9",
        "1e-9",
    ],
)
def test_takes_over_the_limits_are_refused_fast(tmp_path, text, fragment):
    import time

    path = tmp_path / "big.bvh"
    path.write_text(text)
    t0 = time.process_time()
    _assert_one_line_error(path, fragment)
    assert time.process_time() - t0 < 2.0


def test_a_deep_but_allowed_hierarchy_reads_in_linear_time():
    import time

    skel, _ = bvh.parse_bvh(_nested(bvh.MAX_BVH_DEPTH))
    assert skel.n_joints == bvh.MAX_BVH_DEPTH
    t0 = time.process_time()
    skel, _ = bvh.parse_bvh(_flat(bvh.MAX_BVH_JOINTS))
    assert skel.n_joints == bvh.MAX_BVH_JOINTS and time.process_time() - t0 < 1.0


@pytest.mark.parametrize("fps", [1e-3, 0.5, 2000.0, 1e9])
def test_the_writer_refuses_a_frame_time_the_reader_would_refuse(tmp_path, fps):
    root, rot = _random_motion(1)
    with pytest.raises(InputError, match="fps must be from 1 to 1000"):
        bvh.write_bvh(tmp_path / "x.bvh", SKELETON, root, rot, fps)


@pytest.mark.parametrize("fps", [1.0, 1000.0])
def test_the_writer_and_reader_agree_at_the_ends_of_the_frame_time_range(tmp_path, fps):
    root, rot = _random_motion(2)
    bvh.write_bvh(tmp_path / "x.bvh", SKELETON, root, rot, fps)
    skel, _ = bvh.read_bvh(tmp_path / "x.bvh")
    assert skel.fps == pytest.approx(fps)


def test_number_words_side_by_side_are_the_text_of_the_whole_table() -> None:
    from gunbu.motion.bvh_writer import number_words, words_text

    rng = np.random.default_rng(4)
    values = np.round(rng.normal(0.0, 300.0, (50, 7)), 3)
    values[0] = [0.0, -0.0, -0.004, 0.005, 999.994, -999.99, 12.5]
    left, right = number_words(values[:, :3], 2), number_words(values[:, 3:], 2)
    assert left is not None and right is not None
    assert words_text(np.concatenate([left, right], axis=1)) == bvh.format_numbers(values, 2)
    assert number_words(np.array([[1000.0]]), 2) is None  # 100,000 hundredths: beyond the table
    assert number_words(values, 5) is None
