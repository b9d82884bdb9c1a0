"""The transition network of moves and the fill search (METHOD §3.6).

Nodes are moves. The weight of the edge a → b says how easily b follows a: the mismatch of pose and
velocity between the end of a and the start of b (body-relative joint positions, m; velocities in m
per count so the tempo does not matter), plus style and energy continuity. The paper set its weights
from observed dance videos; Gunbu derives them from the moves themselves.

``fill`` runs Dijkstra's method over states (move, counts used, :mod:`gunbu.sequencing`): a
path from the move before the gap to the move after it through moves whose counts sum to exactly
the gap. Each node also costs its distance from the wanted energy, and a small per-call random
jitter drawn from ``rng`` gives different dancers different (still cheap) fills, reproducibly.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from scipy.spatial.distance import cdist

from gunbu.errors import DataError, InputError
from gunbu.motion.graph_cache import cached_weights, weights_key
from gunbu.motion.skeleton import SKELETON, Skeleton
from gunbu.sequencing import CountLattice

if TYPE_CHECKING:
    from gunbu.motion.library import Library

W_POSE = 1.0  # per metre of mean joint mismatch at the join
W_VELOCITY = 0.5  # per metre/count of mean joint-velocity mismatch
W_ENERGY_STEP = 0.3  # per unit of energy jump between neighbours
W_STYLE = 0.15  # a change of style family
W_REPEAT = 0.25  # the same move twice in a row (allowed: dancers repeat, but variety reads better)
W_ENERGY_FIT = 0.4  # per count, per unit of distance from the wanted energy
JITTER_PER_COUNT = 0.05
# Per count of the mirror image of a captured move (``<move>_mirror`` of a move with a genre): the
# reflection of a real dance is not what a dancer danced (real dance has a handed side: the held-out
# AIST++ set's pose distance to the library sources grows 37 % when the sources are mirrored), so the
# network takes a mirror only where its joins are better by more than this; devices that ask for the
# mirror (mirrored halves, left/right placement) still get it.
W_MIRROR = 0.05
# Variety (issue 19): per count of a move (with its mirror) the show has already danced, up to
# REUSE_COUNTS counts of it: a fill samples its genre's vocabulary instead of returning to the same
# few moves whose joins are cheapest (measured: a 4-minute show's fills danced 21-41 distinct moves,
# one of them 23 % of a show's filled counts, and the filled counts were the show's narrowest poses).
W_REUSE = 0.3
REUSE_COUNTS = 16.0
# A move followed by the one its dancer danced next (the same take, from the frame it ends on; a
# mirror by the next mirror): the join is real dance, so it costs nothing, and a fill may dance a
# captured choreography on as it was danced instead of cutting it at every eight (issue 19).
W_CONTINUE = 0.0
SUCCESSORS = 16  # the network keeps each move's cheapest successors (a sparse motion graph)
FILL_CATEGORIES = ("step", "arm", "full_body", "idle", "turn", "jump", "travel")


def _join_features(
    joins: list[tuple[np.ndarray, np.ndarray, float]], skeleton: Skeleton
) -> tuple[np.ndarray, ...]:
    """Body-relative pose and velocity (m/count) at the start and at the end of every move, (M, J*3) each,
    from each move's four join frames (:meth:`Library.join_frames`).

    One forward-kinematics call for the four join frames of all the moves at once.
    """
    n_moves = len(joins)
    root = np.concatenate([j[0] for j in joins])
    rot = np.concatenate([j[1] for j in joins])
    # Scipy's quaternion products: the matrix products differ in the last bits, and those flip fills
    # that tie to 1e-15 (the same two moves in either order), so the network keeps the products its
    # fills were first made with (the show bytes stay the same).
    pos = skeleton.fk(root, rot, quaternion_products=True).reshape(n_moves, 4, skeleton.n_joints, 3)
    pos[..., [0, 2]] -= root.reshape(n_moves, 4, 1, 3)[..., [0, 2]]
    counts_per_frame = np.array([j[2] for j in joins])[:, None, None]
    v_start = (pos[:, 1] - pos[:, 0]) / counts_per_frame
    v_end = (pos[:, 3] - pos[:, 2]) / counts_per_frame
    flat = n_moves, -1
    return pos[:, 0].reshape(flat), v_start.reshape(flat), pos[:, 3].reshape(flat), v_end.reshape(flat)


def _weights(
    joins: list[tuple[np.ndarray, np.ndarray, float]],
    energy: np.ndarray,
    styles: np.ndarray,
    skeleton: Skeleton,
) -> np.ndarray:
    """Edge weights a -> b of every pair of moves (see the module docstring)."""
    start_p, start_v, end_p, end_v = _join_features(joins, skeleton)
    n_joints = skeleton.n_joints
    # Mean per-joint distance: cdist on the flattened vectors gives the RMS-like norm; normalise.
    pose = cdist(end_p, start_p) / np.sqrt(n_joints)
    vel = cdist(end_v, start_v) / np.sqrt(n_joints)
    weights = (
        W_POSE * pose
        + W_VELOCITY * vel
        + W_ENERGY_STEP * np.abs(energy[:, None] - energy[None, :])
        + W_STYLE * (styles[:, None] != styles[None, :])
    )
    weights[np.diag_indices(len(energy))] += W_REPEAT
    result: np.ndarray = weights
    return result


def continuations(spans: list[tuple[str, int, int, bool] | None]) -> tuple[np.ndarray, np.ndarray]:
    """Pairs (a, b) of indices where move b starts on the frame move a ends on, in a's take and on
    a's side (both as danced, or both mirrored): b is what the dancer danced after a."""
    starts: dict[tuple[str, int, bool], list[int]] = {}
    for i, sp in enumerate(spans):
        if sp is not None:
            starts.setdefault((sp[0], sp[1], sp[3]), []).append(i)
    pairs = [
        (i, j)
        for i, sp in enumerate(spans)
        if sp is not None
        for j in starts.get((sp[0], sp[1] + sp[2] - 1, sp[3]), ())
    ]
    src = np.array([p[0] for p in pairs], dtype=int)
    dst = np.array([p[1] for p in pairs], dtype=int)
    return src, dst


def _join_arrays(joins: list[tuple[np.ndarray, np.ndarray, float]]) -> list[np.ndarray]:
    return [np.concatenate([j[0] for j in joins]), np.concatenate([j[1] for j in joins]),
            np.array([j[2] for j in joins], dtype=float)]  # fmt: skip


class MoveGraph:
    """The transition network over a library's moves."""

    def __init__(self, library: Library, skeleton: Skeleton = SKELETON) -> None:
        self.library = library
        self.skeleton = skeleton
        self.names: list[str] = library.names()
        if not self.names:
            raise InputError("the move library is empty; nothing to build a transition network from")
        self.index = {n: i for i, n in enumerate(self.names)}
        joins = library.join_frames(self.names)
        tags = [library.tags_of(n) for n in self.names]
        self.energy = np.array([t.energy for t in tags])
        self.counts = np.array([library.counts_of(n) for n in self.names], dtype=int)
        self.category = np.array([t.category for t in tags])
        self.focus = np.array([t.focus for t in tags])
        self.travels = np.array([t.travels for t in tags])
        self.mirror = np.array(
            [n.endswith("_mirror") and t.genre is not None for n, t in zip(self.names, tags, strict=True)]
        )
        self.base = [n.removesuffix("_mirror") for n in self.names]
        styles = [t.style for t in tags]
        self.weights = cached_weights(
            lambda: weights_key(_join_arrays(joins) + [self.energy], styles, self.names, skeleton),
            len(self.names),
            lambda: _weights(joins, self.energy, np.array(styles), skeleton),
        )
        src, dst = continuations([library.source_span(n) for n in self.names])
        if len(src):
            self.weights[src, dst] = W_CONTINUE
        self._networks: dict[tuple[str | None, bool], tuple[np.ndarray, tuple[np.ndarray, ...]]] = {}
        self._reduced: dict[frozenset[str], MoveGraph] = {}

    def without(self, banned: frozenset[str]) -> MoveGraph:
        """The network without the ``banned`` moves (a few ms to build; kept with this network, so the
        plans of one library share them)."""
        if banned not in self._reduced:
            keep = np.array([i for i, n in enumerate(self.names) if n not in banned], dtype=int)
            self._reduced[banned] = self._part(keep, self.library.without(banned))
        return self._reduced[banned]

    def _part(self, keep: np.ndarray, library: Library) -> MoveGraph:
        """The network of the moves ``keep`` (indices): its weights are these weights' rows and columns."""
        g = object.__new__(MoveGraph)
        g.library, g.skeleton = library, self.skeleton
        g.names = [self.names[i] for i in keep]
        g.index = {n: i for i, n in enumerate(g.names)}
        g.base = [self.base[i] for i in keep]
        for attr in ("energy", "counts", "category", "focus", "travels", "mirror"):
            setattr(g, attr, getattr(self, attr)[keep])
        g.weights = self.weights[np.ix_(keep, keep)]
        g._networks, g._reduced = {}, {}
        return g

    def reuse_cost(self, used: dict[str, int]) -> np.ndarray:
        """Per count of every move, what dancing it again costs: ``W_REUSE`` × its (and its mirror's)
        danced counts ``used`` so far over ``REUSE_COUNTS``, at most ``W_REUSE``."""
        n = np.array([used.get(b, 0) for b in self.base], dtype=float)
        return np.asarray(W_REUSE * np.minimum(n / REUSE_COUNTS, 1.0))

    def cost(self, a: str, b: str) -> float:
        """How hard it is to follow move ``a`` with move ``b`` (0 = seamless)."""
        return float(self.weights[self._idx(a), self._idx(b)])

    def _idx(self, name: str) -> int:
        try:
            return self.index[name]
        except KeyError:
            raise InputError(f"unknown move {name!r} for the transition network") from None

    def _candidates(self, focus: str | None, exclude_travel: bool) -> np.ndarray:
        ok = np.isin(self.category, FILL_CATEGORIES)
        if exclude_travel:
            ok &= ~self.travels
        if focus is not None:
            ok &= (self.focus == focus) | (self.focus == "whole")
        return np.flatnonzero(ok)

    def fill(
        self,
        n_counts: int,
        before: str | None,
        after: str | None,
        energy: float,
        rng: np.random.Generator,
        focus: str | None = None,
        exclude_travel: bool = True,
        reuse: np.ndarray | None = None,
    ) -> list[str]:
        """The cheapest sequence of moves whose counts sum to exactly ``n_counts`` (METHOD §3.6);
        ``reuse``: an extra cost per count of every move (:meth:`reuse_cost`)."""
        n_counts = int(n_counts)
        if n_counts < 0:
            raise InputError(f"cannot fill a gap of {n_counts} counts")
        if n_counts == 0:
            return []
        b_idx = None if before is None else self._idx(before)
        a_idx = None if after is None else self._idx(after)
        jitter = rng.uniform(0.0, JITTER_PER_COUNT, size=len(self.names))
        if reuse is not None:
            jitter = jitter + reuse
        for f, ex in ((focus, exclude_travel), (None, exclude_travel), (None, False)):
            cand, edges = self._network(f, ex)
            if len(cand):
                path = self._search(n_counts, cand, edges, b_idx, a_idx, float(energy), jitter)
                if path is not None:
                    return [self.names[i] for i in path]
        raise DataError(
            f"no sequence of library moves fills exactly {n_counts} counts; "
            "add moves of 1 or 2 counts to the library"
        )

    def _network(self, focus: str | None, exclude_travel: bool) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
        """The candidate moves and their sparse edges (src, dst, weight), built once per filter."""
        key = (focus, exclude_travel)
        if key not in self._networks:
            cand = self._candidates(focus, exclude_travel)
            if len(cand) == 0:
                self._networks[key] = (cand, (np.zeros(0, int), np.zeros(0, int), np.zeros(0)))
            else:
                src, dst = self._successors(cand)
                self._networks[key] = (cand, (src, dst, self.weights[cand[src], cand[dst]]))
        return self._networks[key]

    def _successors(self, cand: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Sparse network edges (i, j) among ``cand`` (local indices): each move's cheapest successors,
        plus the cheapest two of every length so that any count total stays reachable."""
        w = self.weights[np.ix_(cand, cand)]
        m = len(cand)
        k = min(SUCCESSORS, m)
        keep = np.zeros((m, m), dtype=bool)
        best = np.argpartition(w, k - 1, axis=1)[:, :k]
        keep[np.arange(m)[:, None], best] = True
        lengths = self.counts[cand]
        for length in np.unique(lengths):
            cols = np.flatnonzero(lengths == length)
            kk = min(2, len(cols))
            sub = np.argpartition(w[:, cols], kk - 1, axis=1)[:, :kk]
            keep[np.arange(m)[:, None], cols[sub]] = True
        src, dst = np.nonzero(keep)
        return src, dst

    def _search(
        self,
        n: int,
        cand: np.ndarray,
        edges: tuple[np.ndarray, ...],
        before: int | None,
        after: int | None,
        energy: float,
        jitter: np.ndarray,
    ) -> list[int] | None:
        m = len(cand)
        lengths = self.counts[cand]
        node_cost = (
            W_ENERGY_FIT * np.abs(self.energy[cand] - energy) + W_MIRROR * self.mirror[cand] + jitter[cand]
        ) * lengths
        src, dst, w_edge = edges
        lattice = CountLattice(m, n)
        first = lengths <= n
        start_w = (np.zeros(m) if before is None else self.weights[before, cand]) + node_cost
        lattice.from_source(lengths[first], np.flatnonzero(first), start_w[first])
        # Move-to-move edges at every count c where a move can end and the next still fits.
        c = np.arange(int(lengths.min()), n)[:, None]
        end_c = c + lengths[dst][None, :]
        ok = end_c <= n
        cc = np.broadcast_to(c, end_c.shape)[ok]
        ee = np.broadcast_to(np.arange(len(src)), end_c.shape)[ok]
        lattice.add(
            lattice.state(cc, src[ee]), lattice.state(end_c[ok], dst[ee]), w_edge[ee] + node_cost[dst[ee]]
        )
        lattice.to_sink(np.arange(m), np.zeros(m) if after is None else self.weights[cand, after])
        path = lattice.cheapest()
        return None if path is None else [int(cand[i]) for _, i in path]
