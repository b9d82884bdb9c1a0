"""The default character: a mannequin whose face direction, hands and feet read from afar."""

from __future__ import annotations

import numpy as np

from gunbu.export.mannequin import build_mannequin
from gunbu.motion import SKELETON


def _accent_vertices_of(bone: str) -> np.ndarray:
    m = build_mannequin(SKELETON)
    used = np.unique(m.accent_indices)
    return m.positions[used[m.joints[used] == SKELETON.index(bone)]]


def test_a_visor_on_the_front_of_the_head_shows_which_way_the_dancer_faces() -> None:
    m = build_mannequin(SKELETON)
    visor = _accent_vertices_of("head")
    head = m.bind_joint_positions[SKELETON.index("head")]
    assert len(visor) > 0
    # In front (+z, the way the rest pose faces) and at eye level, spanning both eyes.
    assert visor[:, 2].min() > head[2] + 0.03
    assert np.ptp(visor[:, 0]) > 0.12


def test_gloves_and_shoes_are_in_the_accent_part_and_the_shoes_stand_on_the_floor() -> None:
    for bone in ("leftHand", "rightHand", "leftFoot", "rightFoot", "leftToes", "rightToes"):
        assert len(_accent_vertices_of(bone)) > 0, bone
    shoes = np.concatenate([_accent_vertices_of(b) for b in ("leftFoot", "leftToes")])
    assert abs(shoes[:, 1].min()) < 0.003  # soles on the floor, not in it
    # Larger than the wrist: the hands read as hands at the back of a hall.
    glove = _accent_vertices_of("leftHand")
    assert np.ptp(glove[:, 1]) > 0.08


def test_the_body_and_the_accent_parts_share_no_triangle() -> None:
    m = build_mannequin(SKELETON)
    body = {tuple(sorted(t)) for t in m.indices.reshape(-1, 3)}
    accent = {tuple(sorted(t)) for t in m.accent_indices.reshape(-1, 3)}
    assert body and accent and not body & accent
