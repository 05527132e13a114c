"""The analysis of one piece of music: band powers per frame, onsets and the tempo.

Frames are ``FRAME`` samples (Hann window, float64 FFT) every ``HOP`` samples at
:data:`~demokit.audio.decode.RATE`, centred: frame k describes time ``k * HOP / RATE``.
Each frame's power spectrum is summed into sixth-of-an-octave bands from 20 Hz up (at
least one FFT bin each) and kept as float32: small enough to cache, and everything the
script reads (levels, onsets, tempo) is computed from those float32 values, so a fresh
analysis and a cached one give bit-identical results.

Onsets: the spectral flux of log band powers (how much louder each band got since the
previous frame), peak-picked against a moving average. Tempo: the autocorrelation of
that flux picks the beat period (60..200 BPM, mildly preferring 120), refined by
folding the flux at candidate periods (the sharpest fold wins); the fold's peak is the
beat phase; a least-squares line through the onsets near that grid refines both.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from demokit.audio.decode import RATE

FRAME = 1024
HOP = 256
FRAME_RATE = RATE / HOP
BANDS_PER_OCTAVE = 6
LOWEST_HZ = 20.0
#: Frames per FFT batch (bounds memory: 2048 frames of 1024 float64 samples = 16 MB).
BATCH = 2048
#: Levels more than 60 dB below the music's loudest moment count as silence.
FLOOR = 1e-3
MIN_BPM, MAX_BPM, PREFERRED_BPM = 60.0, 200.0, 120.0
FOLD_BINS = 64
#: The flux of a sharp attack peaks one frame before the frame centred on it (measured
#: with clicks: 12 ms early at HOP 256), so onset times are one frame later than the peak.
ONSET_LAG_FRAMES = 1
#: Half the period wins when it correlates at least this well (share of the best).
HALF_PERIOD_SHARE = 0.8
#: Bands below this (Hz) set the beat phase.
BEAT_BASS_HZ = 200.0
#: Named bands (Hz) for ``{audio: bass}`` and friends.
NAMED_BANDS = {"bass": (20.0, 150.0), "mid": (150.0, 2000.0), "treble": (2000.0, RATE / 2)}


def band_bins() -> np.ndarray:
    """FFT bin indices where the bands start (and the last one ends)."""
    df = RATE / FRAME
    octaves = np.log2((RATE / 2) / LOWEST_HZ)
    hz = LOWEST_HZ * 2.0 ** (np.arange(int(octaves * BANDS_PER_OCTAVE) + 1) / BANDS_PER_OCTAVE)
    bins = np.unique(np.clip(np.rint(hz / df).astype(np.int64), 1, FRAME // 2))
    return np.append(bins[:-1], FRAME // 2 + 1)


@dataclass(frozen=True)
class Analysis:
    """What the script can use of one music file (see the module docstring)."""

    band_power: np.ndarray  #: (frames, bands) float32
    band_edges: np.ndarray  #: (bands + 1,) Hz
    onsets: np.ndarray  #: onset times, seconds
    bpm: float
    offset: float  #: the first beat, seconds (-1/8 <= offset < 7/8 of a beat)
    duration: float  #: seconds of music

    @property
    def frames(self) -> int:
        return len(self.band_power)

    @property
    def beats(self) -> np.ndarray:
        """Beat times (seconds) of the detected tempo over the whole music (none without one)."""
        if self.bpm <= 0:
            return np.zeros(0)
        period = 60.0 / self.bpm
        return self.offset + period * np.arange(int(max(self.duration - self.offset, 0.0) / period) + 1)

    def band_indices(self, lo: float, hi: float) -> np.ndarray:
        """The bands whose centre lies in ``lo..hi`` Hz (at least the one nearest the middle)."""
        e = self.band_edges
        centre = np.sqrt(e[:-1] * e[1:])
        inside = np.nonzero((centre >= lo) & (centre <= hi))[0]
        if len(inside) == 0:
            middle = np.sqrt(max(lo, LOWEST_HZ) * max(hi, LOWEST_HZ))
            inside = np.array([int(np.argmin(np.abs(np.log(centre / middle))))])
        return inside

    def level(self, lo: float, hi: float) -> np.ndarray:
        """Per-frame amplitude of ``lo..hi`` Hz, 0..1 (1 = that band's loudest frame)."""
        idx = self.band_indices(lo, hi)
        return self._normalised(np.sqrt(self.band_power[:, idx].astype(np.float64).sum(axis=1)))

    def rms(self) -> np.ndarray:
        """Per-frame loudness of the whole spectrum, 0..1."""
        return self._normalised(self._total())

    def _total(self) -> np.ndarray:
        return np.sqrt(self.band_power.astype(np.float64).sum(axis=1))

    def _normalised(self, amplitude: np.ndarray) -> np.ndarray:
        loudest = float(self._total().max(initial=0.0))
        peak = max(float(amplitude.max(initial=0.0)), FLOOR * loudest)
        return amplitude / peak if peak > 0 else np.zeros_like(amplitude)

    def pulses(self, times: np.ndarray) -> np.ndarray:
        """Per-frame 1.0 at the frames nearest ``times``, 0 elsewhere (onset and beat sources)."""
        out = np.zeros(self.frames)
        k = np.rint(np.asarray(times) * FRAME_RATE).astype(np.int64)
        out[k[(k >= 0) & (k < self.frames)]] = 1.0
        return out


def band_power(samples: np.ndarray) -> np.ndarray:
    """(frames, bands) float32 power of centred Hann frames every HOP samples."""
    bins = band_bins()
    frames = 1 + len(samples) // HOP
    padded = np.zeros((frames - 1) * HOP + FRAME)
    padded[FRAME // 2 : FRAME // 2 + len(samples)] = samples
    view = sliding_window_view(padded, FRAME)[::HOP]
    window = np.hanning(FRAME + 1)[:-1]  # periodic Hann
    scale = 1.0 / window.sum() ** 2
    out = np.empty((frames, len(bins) - 1), dtype=np.float32)
    for s in range(0, frames, BATCH):
        spectrum = np.fft.rfft(view[s : s + BATCH] * window, axis=1)
        power = (spectrum.real**2 + spectrum.imag**2) * scale
        out[s : s + BATCH] = np.add.reduceat(power[:, : bins[-1]], bins[:-1], axis=1)
    return out


def onset_strength(power: np.ndarray) -> np.ndarray:
    """Spectral flux of log band power, 0..1 (the music starts after silence)."""
    p = power.astype(np.float64)
    reference = FLOOR**2 * float(p.max(initial=0.0))
    if reference <= 0:
        return np.zeros(len(p))
    logp = np.log1p(p / reference)
    flux = np.maximum(np.diff(logp, axis=0, prepend=0.0), 0.0).sum(axis=1)  # silence before the music
    top = flux.max()
    return flux / top if top > 0 else flux


def pick_onsets(strength: np.ndarray, threshold: float = 0.1, delta: float = 0.05) -> np.ndarray:
    """Frames where the flux is a local maximum (±3 frames), above ``threshold`` and
    ``delta`` above its average over the 10 frames before; at least 4 frames apart."""
    n = len(strength)
    if n < 3:
        return np.zeros(0, dtype=np.int64)
    before, around = 10, 3
    padded = np.concatenate([np.zeros(before), strength, np.zeros(around)])
    local_max = sliding_window_view(padded[before - around :], 2 * around + 1)[:n].max(axis=1)
    average = sliding_window_view(padded, before + 1)[:n].mean(axis=1)
    candidates = np.nonzero((strength >= local_max) & (strength >= threshold) & (strength >= average + delta))[0]
    picked: list[int] = []
    for k in candidates.tolist():
        if not picked or k - picked[-1] >= 4:
            picked.append(k)
    return np.array(picked, dtype=np.int64)


def _period_guess(strength: np.ndarray) -> float | None:
    """The beat period in frames from the flux's autocorrelation, or None (no rhythm).

    The flux is blurred over ±2 frames first, so a beat period between two whole frames
    is not missed. When half the best period correlates nearly as well, the half is the
    beat (clicks at 170 BPM also repeat every 85).
    """
    o = np.convolve(strength, [1.0, 4.0, 6.0, 4.0, 1.0], mode="same")
    o -= o.mean()
    n = len(o)
    size = 1 << int(np.ceil(np.log2(2 * n)))
    spectrum = np.fft.rfft(o, size)
    acf = np.fft.irfft(spectrum.real**2 + spectrum.imag**2, size)[:n]
    lo, hi = int(np.floor(60.0 / MAX_BPM * FRAME_RATE)), int(np.ceil(60.0 / MIN_BPM * FRAME_RATE))
    if hi >= n or acf[0] <= 0:
        return None
    lags = np.arange(lo, hi + 1)
    prior = np.exp(-0.5 * np.log2(60.0 * FRAME_RATE / lags / PREFERRED_BPM) ** 2)
    score = acf[lags] * prior
    best = int(np.argmax(score))
    if acf[lags[best]] <= 0:
        return None
    lag = float(lags[best])
    if 0 < best < len(lags) - 1:
        lag += _vertex(score[best - 1], score[best], score[best + 1])
    half = int(round(lag / 2))
    if half >= lo and acf[half - 1 : half + 2].max() >= HALF_PERIOD_SHARE * acf[lags[best]]:
        return lag / 2
    return lag


def _vertex(a: float, b: float, c: float) -> float:
    """Where the parabola through (-1, a), (0, b), (1, c) peaks (0 unless b is a true peak)."""
    curve = a - 2 * b + c
    return float(0.5 * (a - c) / curve) if curve < 0 else 0.0


def _first_beat(beats: float) -> float:
    """A beat position (in beats) as the first beat: within -1/8..7/8, so a beat a hair
    before the music starts counts as the beat at its start."""
    return (beats + 0.125) % 1.0 - 0.125


def _fold(strength: np.ndarray, period: float) -> np.ndarray:
    """The flux summed by beat phase (FOLD_BINS bins), circularly smoothed [1, 2, 1]."""
    phase = np.floor((np.arange(len(strength)) / period % 1.0) * FOLD_BINS).astype(np.int64) % FOLD_BINS
    hist = np.bincount(phase, weights=strength, minlength=FOLD_BINS)
    return np.roll(hist, 1) + 2 * hist + np.roll(hist, -1)


def _refine(strength: np.ndarray, guess: float) -> float:
    """The period (frames) near ``guess`` whose fold is sharpest: ±3 %, then finer around the best."""
    best, span = guess, 0.03 * guess
    for _ in range(3):
        periods = best + np.linspace(-span, span, 41)
        best = float(periods[int(np.argmax([_fold(strength, p).max() for p in periods]))])
        span /= 20.0
    return best


def tempo(strength: np.ndarray, bass_strength: np.ndarray) -> tuple[float, float]:
    """(bpm, first beat in seconds); (0, 0) when there is no rhythm.

    The period comes from all bands; the phase from the bass bands' flux where it has a
    clear peak (beats are where the kick drum and the bass hit, offbeat hi-hats are not).
    """
    guess = _period_guess(strength)
    if guess is None:
        return 0.0, 0.0
    period = _refine(strength, guess)
    fold = _fold(bass_strength, period)
    if fold.max() < 1.5 * fold.mean():
        fold = _fold(strength, period)
    peak = int(np.argmax(fold))
    shift = _vertex(fold[peak - 1], fold[peak], fold[(peak + 1) % FOLD_BINS])
    phase = (peak + 0.5 + shift) / FOLD_BINS + ONSET_LAG_FRAMES / period
    return 60.0 * FRAME_RATE / period, _first_beat(phase) * period / FRAME_RATE


def fit_grid(onsets: np.ndarray, bpm: float, offset: float) -> tuple[float, float]:
    """The beat grid refined by least squares on the onsets within 1/8 beat of it (frame
    times are coarse; dozens of onsets pin the period down far finer than one frame)."""
    if bpm <= 0:
        return bpm, offset
    period = 60.0 / bpm
    k = np.rint((onsets - offset) / period)
    near = np.abs(onsets - offset - k * period) < period / 8
    k, t = k[near], onsets[near]
    if len(k) < 4 or k.max() - k.min() < 2:
        return bpm, offset
    km, tm = k.mean(), t.mean()
    slope = float(((k - km) * (t - tm)).sum() / ((k - km) ** 2).sum())
    return 60.0 / slope, _first_beat(float(tm - slope * km) / slope) * slope


def analyse(samples: np.ndarray) -> Analysis:
    """Analyse mono float64 samples at RATE Hz."""
    power = band_power(samples)
    strength = onset_strength(power)
    bins = band_bins()
    edges = bins * (RATE / FRAME)
    bass = np.sqrt(edges[:-1] * edges[1:]) < BEAT_BASS_HZ
    onsets = (pick_onsets(strength) + ONSET_LAG_FRAMES) / FRAME_RATE
    bpm, offset = fit_grid(onsets, *tempo(strength, onset_strength(power[:, bass])))
    return Analysis(
        band_power=power,
        band_edges=edges,
        onsets=onsets,
        bpm=bpm,
        offset=offset,
        duration=len(samples) / RATE,
    )
