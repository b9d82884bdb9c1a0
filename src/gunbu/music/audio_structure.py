"""Structure of a recording: sections and their repeats from beat-synchronous features (issue 14).

The recording has no tracks or notes, so what marks a section is what the listener hears change or
come back: harmony (constant-Q chroma), timbre (MFCC) and loudness. The repetition structure comes
from McFee & Ellis's Laplacian segmentation ("Analyzing song structure with spectral clustering",
ISMIR 2014), built from librosa's segment tools: a beat-level recurrence graph of time-delay-stacked
chroma (librosa.segment.recurrence_matrix, affinity weights), its repeated paths enhanced along the
diagonal (librosa.segment.path_enhance), joined with a sequence graph linking each beat to its
neighbour by timbre similarity; the first eigenvectors of the graph's normalised Laplacian give each
beat a position in "repetition space", in which beats of the same repeated part lie together.

Those coordinates, pooled per bar, are one more feature block of the shared
:func:`gunbu.music.structure.segment` (checkerboard novelty on the bar grid, boundaries by dynamic
programming with the phrase-length prior, segments clustered into families, the chorus rule of the
MIDI path), so boundaries fall on bar lines and the chorus is the most repeated, fullest family.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import eigh
from scipy.ndimage import median_filter
from scipy.sparse.csgraph import laplacian


def stack(x: np.ndarray, steps: int) -> np.ndarray:
    """Time-delay embedding of (d, n) beat features over ``steps`` beats (librosa.feature.stack_memory,
    edge padding: the first beats repeat their own values)."""
    import librosa

    value: np.ndarray = librosa.feature.stack_memory(x, n_steps=steps, mode="edge")
    return value


def repetition_embedding(
    harmony: np.ndarray, timbre: np.ndarray, k: int, width: int = 3, stack_beats: int = 4
) -> np.ndarray:
    """(n, k) Laplacian eigenvector coordinates of each beat (McFee & Ellis 2014, eq. 1-9).

    ``harmony`` is (d, n) beat-synchronous chroma or log-CQT, ``timbre`` (m, n) MFCC; ``width`` the
    fewest beats between two beats that may be linked as a repeat (not neighbours)."""
    import librosa

    n = harmony.shape[1]
    if n < max(8, 2 * width + 2):
        return np.zeros((n, k))
    rec = librosa.segment.recurrence_matrix(
        stack(harmony, stack_beats), width=width, mode="affinity", sym=True
    )
    rec = librosa.segment.path_enhance(rec, 15, window="hann", n_filters=5, zero_mean=False)
    rec = np.nan_to_num(np.asarray(rec, dtype=float))
    step = np.sum(np.diff(timbre, axis=1) ** 2, axis=0)
    sigma = float(np.median(step)) or 1.0
    link = np.exp(-step / sigma)
    seq = np.diag(link, 1) + np.diag(link, -1)
    deg_seq, deg_rec = seq.sum(axis=1), rec.sum(axis=1)
    # Balance the two graphs so a beat's random walk is as likely to follow time as a repeat (eq. 7).
    mu = float(deg_seq @ (deg_seq + deg_rec) / max(np.sum((deg_seq + deg_rec) ** 2), 1e-12))
    graph = mu * rec + (1.0 - mu) * seq
    lap = laplacian(graph, normed=True)
    _, vecs = eigh(lap, subset_by_index=[0, min(k, n) - 1])
    vecs = median_filter(vecs, size=(9, 1), mode="nearest")
    # Normalise rows by their cumulative energy (eq. 9): beats of one part share a direction.
    norm = np.sqrt(np.cumsum(vecs**2, axis=1))[:, -1:]
    out: np.ndarray = vecs / np.maximum(norm, 1e-9)
    return out


# Dev knobs (to be moved to params.toml once chosen).
KNOBS: dict[str, float] = {
    "k": 6,
    "w_repeat": 1.0,
    "w_chroma": 1.0,
    "w_timbre": 1.0,
    "w_dynamics": 0.6,
    "use_cqt_chroma": 1,
    "bar_stack": 0,
    "w_db_accent": 0.5,
}


def recording_sections(
    cqt_db: np.ndarray,
    chroma: np.ndarray,
    mfcc: np.ndarray,
    dynamics: np.ndarray,
    energy: np.ndarray,
    bars: np.ndarray,
    min_units: int,
) -> tuple[list[int], list[str]]:
    """Section bounds (count indices, 0 … n) and labels from beat-synchronous features: ``cqt_db``
    (72, n), ``chroma`` (12, n), ``mfcc`` (13, n), ``dynamics`` (n, d) and ``energy`` (n,) per count;
    ``bars`` the counts that start a bar; ``min_units`` the shortest section in bars."""
    from gunbu.music.features import pool
    from gunbu.music.structure import segment

    n = len(energy)
    kn = KNOBS
    emb = repetition_embedding(cqt_db, mfcc, int(kn["k"]))
    blocks = {
        "chroma": pool(chroma.T, bars, n),
        "timbre": pool(mfcc.T, bars, n),
        "dynamics": pool(dynamics, bars, n),
    }
    weights = {"chroma": kn["w_chroma"], "timbre": kn["w_timbre"], "dynamics": kn["w_dynamics"]}
    if kn["w_repeat"] > 0:
        blocks["repeat"] = pool(emb, bars, n)
        weights["repeat"] = kn["w_repeat"]
    st = segment(blocks, pool(energy, bars, n), max(1, min_units), weights=weights)
    bounds = [0] + [int(bars[b]) for b in st.bounds[1:-1]] + [n]
    return bounds, list(st.labels)
