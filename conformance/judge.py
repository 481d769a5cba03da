"""The judge: an Expectation (the reference's promise) against a Frame (what a backend drew).

It imports the contract (the two answers, and the Target a cleared frame is made of) and
nothing else of the project: the reference and the backends meet here only as data
(docs/architecture.md), as dEQP's image verifiers know neither the reference renderer nor GL.
Policies, thresholds and metrics live here.

docs/policy.md. A pixel is *bad* when no candidate value of the reference (the ideal, or for an
ambiguous pixel any of its legitimate alternatives) lies within the reference's per-pixel
tolerance, plus the tier's extra, on every channel. Two tiers:

- strict: the reference's tolerance as given (+ `Policy.color_strict_extra`, normally 0) with no
  bad pixel allowed → ``pass``;
- relaxed: a wider tolerance (`Policy.color_relaxed_extra`: the quality warning tier, as dEQP
  widens colour/LOD bits for texture filtering) and optionally a small allowed fraction of bad
  pixels → ``warn``;
- beyond that → ``fail``.

Depth is judged the same way where the policy asks for it. SSIM is always reported and gates
only where the policy names `ssim_min` (perceptual features). Every threshold below is a named
constant with its reason; docs/policy.md lists them per feature.

Nothing here raises on a bad frame: a wrong shape, a missing depth buffer or NaN colours are
verdicts (``fail`` with a reason), because they are the renderer's fault, not the harness's.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from conformance.contract.expectation import Expectation
from conformance.contract.frame import Frame
from conformance.contract.scene import Target

# ---------------------------------------------------------------- statuses

STATUSES = ("pass", "warn", "fail")  # best to worst; the runner adds timeout/crash/... beyond


def worst(*statuses: str) -> str:
    """The worse of judge statuses (pass < warn < fail)."""
    return max(statuses, key=STATUSES.index)


# ---------------------------------------------------------------- thresholds, each with its reason

# Colour, strict tier. The reference's tolerance already holds the format's quantisation step,
# the backend's declared arithmetic error and the pixel's sensitivity to declared precision;
# the strict tier adds nothing on top.
STRICT_COLOR_EXTRA = 0.0

# Colour, relaxed tier: as if the backend computed colour two bits coarser than it declares
# (dropping two bits of an 8-bit channel moves a value by at most 3 steps). Differences this
# small are a precision/quality issue, worth a warning, not a broken feature; every bug we plant
# (wrong fill rule, affine interpolation, transposed matrix, wrong lighting term) moves pixels
# by far more than 3/255 somewhere in the feature's cases, except truncation to 8 bits (one
# step), which the bias verdict catches.
RELAXED_COLOR_EXTRA = 3.0 / 255.0

# Lit features, relaxed tier: a float32 pow(R·V, h) with h up to 128 and float32 normal
# renormalisation can drift by a few 8-bit steps where the highlight is steep, beyond what a
# first-order sensitivity captures. Six steps (2.4%) is still far below any missing or
# misplaced lighting term.
RELAXED_LIGHTING_EXTRA = 6.0 / 255.0

# Strict tier: no unambiguous bad pixel at all. Coverage bugs (fill rule, cracks, clipping)
# show as a handful of pixels, so any allowance here would hide exactly what we look for.
STRICT_BAD_FRACTION = 0.0

# Relaxed tier, geometric features: none either. A pixel that is wrong even with the widened
# tolerance is a wrong pixel, and geometry bugs are few-pixel bugs.
RELAXED_BAD_FRACTION = 0.0

# Relaxed tier, lit features: isolated pixels at the peak of a sharp highlight (see
# RELAXED_LIGHTING_EXTRA) may exceed even the widened tolerance; one in a thousand pixels (4 of
# a 64x64 image) is a warning. A wrong lighting model changes far more of a lit object.
RELAXED_LIT_BAD_FRACTION = 0.001

# Depth, strict tier: the reference's depth tolerance already holds the format's step and the
# declared depth ulps.
STRICT_DEPTH_EXTRA = 0.0

# Depth, relaxed tier: one step of a 16-bit buffer. Depth arithmetic as coarse as the coarsest
# format the lecture names is a quality warning, not a visibility bug (those change depth by far
# more, or change colour).
RELAXED_DEPTH_EXTRA = 1.0 / 65535.0

# Comparison slack for colour: a float32 readback of k/255 differs from the float64 k/255 by
# up to ~6e-8; 1e-6 absorbs that and is still 4000 times smaller than one 8-bit step.
COLOR_EPSILON = 1e-6

# Comparison slack for depth: half a float32 ulp at 1.0 (2^-25), the rounding of a depth value
# read back through float32 (GL reads depth as f4). It is half a d24 step, so it can never
# merge two d24 levels.
DEPTH_EPSILON = 2.0 ** -25

# SSIM, Wang et al. (2004) settings (docs/policy.md).
SSIM_SIGMA = 1.5
SSIM_K1 = 0.01
SSIM_K2 = 0.03
SSIM_DATA_RANGE = 1.0
# The Gaussian window skimage uses with sigma 1.5 (truncate 3.5): 11 taps. Images with a side
# shorter than this get the single-window (global statistics) form of the same formula.
SSIM_WINDOW = 2 * int(3.5 * SSIM_SIGMA + 0.5) + 1

# PSNR of identical images is infinite; reports and JSON need a number. 100 dB is beyond any
# real difference of [0,1] images held in float32 (one float32 ulp everywhere is ~150 dB,
# one 8-bit step everywhere is 48 dB) and reads as "identical".
PSNR_IDENTICAL_DB = 100.0

# Error given to a non-finite (NaN/inf) channel in the error map: the largest error a [0,1]
# channel can have against a [0,1] reference, so metrics stay finite and JSON-serialisable.
NONFINITE_ERROR = 1.0

# score(): weight of one bad pixel against the worst error (in [0,1]), so that hypothesis'
# target() prefers more bad pixels first and, among equals, the larger error.
SCORE_BAD_PIXEL = 1.0
SCORE_SHAPE_MISMATCH = 1e9  # worse than any frame of the right shape

# Lit features: the relaxed tier's allowance of bad pixels (RELAXED_LIT_BAD_FRACTION) forgives only
# *steep* pixels, where the declared precision alone moves the exact colour by at least a quarter
# of an 8-bit step (the reference's first-order sensitivity, Expectation.color_sensitivity): that is
# where the first-order tolerance is least reliable (the flank of a sharp highlight). A pixel whose
# colour is not steep (the background beside a silhouette, a flat lit face) is never forgiven, so a
# coverage error cannot hide in the allowance.
STEEP_SENSITIVITY = 0.25 / 255.0

# ---------------------------------------------------------------- bias (see bias_sums, bias_verdict)
#
# Per-pixel tolerances cannot see a renderer that is one step off in the same direction on many
# pixels (floor(c·255) instead of round(c·255) passes every pixel check). The bias check looks at
# the signed error of the 8-bit channels, in steps of 1/255, over the pixels where the rounding of
# a correct renderer is *decided*:
#   - unambiguous, and not a bad pixel (those are the pixel check's business); and every
#     candidate of the reference has the ideal's value (a candidate within tolerance does not
#     make a pixel ambiguous, but a renderer may still take it: the terminator decided the
#     other way moves a faint highlight by a step or two);
#   - the exact colour strictly inside (0, 1): at the clamp bounds every renderer is exact, and
#     so is the default clear colour (0, 0, 0, 1) and the alpha of opaque colours;
#   - the exact colour (Expectation.color_exact) farther than its sensitivity plus
#     BIAS_TIE_MARGIN from a rounding boundary k + 1/2: nearer, a correct renderer may round either
#     way, and systematically so (float32(0.9)·255 = 229.49999 < 229.5: every pixel of a flat
#     triangle of colour 0.9 rounds down).
# On these pixels a correct renderer's error is 0 up to arithmetic beyond the first-order model,
# which has no preferred sign; truncation is −1 on every pixel whose exact colour has a fraction
# above one half, about −0.5 step on average.
#
# Bound (Hoeffding). Pixels are not independent: all pixels of one example and channel whose ideal
# has the same 8-bit level are taken as one variable, which may be wholly correlated (a flat
# triangle is one computation). Group g's error sum lies in [−R_g, R_g], R_g = Σ r_i with r_i the
# largest error the pixel check admits there (1 step for shading_ulps = 1). Assuming independence
# only across groups, P(|Σ e| ≥ t) ≤ 2·exp(−t²/(2·Σ R_g²)), so
#   |Σ e| ≤ BIAS_ALLOWANCE·N + BIAS_Z·sqrt(Σ R_g²)
# holds for a correct renderer with probability 1 − BIAS_FALSE_ALARM per channel and cell.

# Arithmetic beyond the first-order sensitivity (float32 lighting, pow with h up to 128, the
# float-to-unorm conversion): a few 1e-3 steps; 1/64 step is several times that.
BIAS_TIE_MARGIN = (1.0 / 64.0) / 255.0

# Systematic error a correct renderer may have on decided pixels, as a mean, in steps: a
# renderer that keeps a sub-step offset (fixed-point colour interpolation with a few fraction bits
# cut, a biased float-to-unorm rounding of exact ties) shifts the mean by about that offset.
# Truncation (−0.5) is eight times this.
BIAS_ALLOWANCE = 1.0 / 16.0

# False-alarm probability of the Hoeffding term, per channel and cell, and the factor it gives:
# sqrt(2·ln(2/α)). A CI run makes some 10^3 such tests; a week of nightly runs, some 10^4.
BIAS_FALSE_ALARM = 1e-6
BIAS_Z = math.sqrt(2.0 * math.log(2.0 / BIAS_FALSE_ALARM))
CHANNELS = "RGBA"


# ---------------------------------------------------------------- policy

@dataclass(frozen=True)
class Policy:
    """How one feature is judged. Defaults are the geometric-feature policy.

    check_color, check_depth: which buffers gate the status (metrics are always reported).
    color_strict_extra, color_relaxed_extra: absolute colour tolerance added to the
        reference's per-pixel tolerance in the strict and relaxed tiers.
    strict_bad_fraction, relaxed_bad_fraction: fraction of pixels allowed to be bad in each
        tier (strict is 0: any unambiguous bad pixel leaves the strict tier).
    ssim_min: SSIM below this fails the example; None for non-perceptual features.
    depth_strict_extra, depth_relaxed_extra, depth_relaxed_bad_fraction: the same for depth.
    steep_sensitivity: when set, relaxed_bad_fraction forgives only pixels whose colour
        sensitivity (Expectation.color_sensitivity, any channel) is at least this; any other
        pixel beyond the relaxed tier fails. None: it forgives any pixel.
    check_bias: record the per-channel signed-error sums (bias_sums) that the cell's bias
        verdict (bias_verdict) adds up; only where colour is checked.
    color_extra_steps: colour tolerance added in both tiers, in steps of the target's colour
        format (Expectation.color_step; nothing for a float format): 0.5 accepts either of the two
        nearest stored values, as OpenGL's conversion to fixed point does (profile `gl`).
    flip: also report FLIP (NVIDIA's perceptual difference, the `flip-evaluator` package) as
        the metric `flip`, for features where a perceptual error map is what a reader of a
        filtering difference wants; a metric only, never the verdict.
    reasons: why this policy, in a sentence, for docs and reports.
    """
    check_color: bool = True
    check_depth: bool = False
    color_strict_extra: float = STRICT_COLOR_EXTRA
    color_relaxed_extra: float = RELAXED_COLOR_EXTRA
    strict_bad_fraction: float = STRICT_BAD_FRACTION
    relaxed_bad_fraction: float = RELAXED_BAD_FRACTION
    ssim_min: float | None = None
    depth_strict_extra: float = STRICT_DEPTH_EXTRA
    depth_relaxed_extra: float = RELAXED_DEPTH_EXTRA
    depth_relaxed_bad_fraction: float = RELAXED_BAD_FRACTION
    steep_sensitivity: float | None = None
    check_bias: bool = True
    color_extra_steps: float = 0.0
    flip: bool = False
    reasons: str = ""

    def __post_init__(self):
        for name in ("color_strict_extra", "color_relaxed_extra", "depth_strict_extra",
                     "depth_relaxed_extra", "color_extra_steps"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"Policy.{name} must be >= 0")
        if self.color_relaxed_extra < self.color_strict_extra:
            raise ValueError("Policy.color_relaxed_extra must be >= color_strict_extra")
        if self.depth_relaxed_extra < self.depth_strict_extra:
            raise ValueError("Policy.depth_relaxed_extra must be >= depth_strict_extra")
        for name in ("strict_bad_fraction", "relaxed_bad_fraction", "depth_relaxed_bad_fraction"):
            if not 0 <= getattr(self, name) <= 1:
                raise ValueError(f"Policy.{name} must lie in [0, 1]")
        if self.relaxed_bad_fraction < self.strict_bad_fraction:
            raise ValueError("Policy.relaxed_bad_fraction must be >= strict_bad_fraction")
        if self.ssim_min is not None and not -1 <= self.ssim_min <= 1:
            raise ValueError("Policy.ssim_min must lie in [-1, 1] or be None")
        if self.steep_sensitivity is not None and not self.steep_sensitivity >= 0:
            raise ValueError("Policy.steep_sensitivity must be >= 0 or None")

    def to_dict(self) -> dict:
        return asdict(self)


# ---------------------------------------------------------------- verdict

@dataclass
class Verdict:
    """The judge's answer for one example.

    status: 'pass' | 'warn' | 'fail'.
    metrics: plain floats/ints (JSON-serialisable): bad_pixels, bad_fraction,
        relaxed_bad_pixels, ssim, psnr, max_abs, mean_abs, ambiguous_fraction, ... and
        depth_bad_pixels, depth_max_abs, ... when depth is checked.
    reason: one line for people.
    bad_mask: (H, W) bool, pixels bad in the strict tier (colour, or depth when checked).
    error_map: (H, W) float, the largest channel error against the nearest candidate.
    depth_error_map: (H, W) float |depth - nearest depth candidate|, or None.
    worst: the worst bad colour pixel's channel beyond its tolerance, {"pixel": [x, y], "channel",
        "measured": |frame − nearest candidate|, "bound": the tolerance there}, or None.
    rule: the specification's rule a failure breaks ({"cite", "quote", …}; profiles.judge_as), or None.
    """
    status: str
    metrics: dict
    reason: str
    bad_mask: np.ndarray
    error_map: np.ndarray
    depth_error_map: np.ndarray | None = None
    worst: dict | None = None
    rule: dict | None = None

    def to_dict(self) -> dict:
        out = {"status": self.status, "reason": self.reason, "metrics": dict(self.metrics)}
        if self.rule:
            out["rule"] = dict(self.rule)
        return out


def score(verdict: Verdict) -> float:
    """How bad a verdict is, for hypothesis.target(): larger = worse, always finite."""
    m = verdict.metrics
    if m.get("shape_mismatch"):
        return SCORE_SHAPE_MISMATCH
    value = (SCORE_BAD_PIXEL * (m.get("bad_pixels", 0) + m.get("relaxed_bad_pixels", 0)
                                + m.get("depth_bad_pixels", 0))
             + m.get("max_abs", 0.0) + m.get("depth_max_abs", 0.0))
    return float(value) if math.isfinite(value) else SCORE_SHAPE_MISMATCH


def drawn_pixels(expectation: Expectation, target: Target) -> int:
    """How many pixels of the reference's ideal image differ from the cleared target: what an
    example can show at all. A scene that draws (almost) nothing only checks that a backend
    draws nothing too; the harness rejects such generated scenes (Feature.min_drawn_pixels).

    A cleared pixel holds the clear colour as the format stores it, within half a colour step
    of the clear colour itself; a drawn pixel differs from it by more.
    """
    ideal = np.asarray(expectation.color, dtype=np.float64)
    step = expectation.color_step
    slack = (0.0 if step is None else step / 2) + COLOR_EPSILON
    clear = np.asarray(target.clear_color, dtype=np.float64)
    return int(np.count_nonzero(np.any(np.abs(ideal - clear) > slack, axis=-1)))


# ---------------------------------------------------------------- the judge

def judge(expectation: Expectation, frame: Frame, policy: Policy | None = None) -> Verdict:
    """Judge what a backend read back against what the reference promises, under `policy`."""
    policy = policy or Policy()
    ideal = np.asarray(expectation.color, dtype=np.float64)
    if ideal.ndim != 3 or ideal.shape[-1] != 4:
        raise ValueError(f"expectation.color must be (H, W, 4), got {ideal.shape}")  # harness bug
    h, w = ideal.shape[:2]
    got = np.asarray(frame.color)
    if got.shape != ideal.shape:
        return _mismatch(h, w, f"colour shape {tuple(got.shape)} != expected {tuple(ideal.shape)}")
    got = got.astype(np.float64)
    e = _color_errors(expectation, got, ideal, policy)
    metrics = _color_metrics(expectation, got, ideal, e, policy)
    statuses, reasons = [], []
    bad_mask = e.strict_bad.copy()
    if policy.check_color:
        _judge_color(expectation, got, e, policy, metrics, statuses, reasons)
    else:
        bad_mask[:] = False
    depth_error_map = None
    if policy.check_depth and expectation.depth is not None:
        depth_error_map = _judge_depth_buffer(expectation, frame, policy, metrics, statuses, reasons, bad_mask)

    status = worst("pass", *statuses)
    if status == "pass":
        reason = f"ok: max Δ={metrics['max_abs']:.3g}, SSIM {metrics['ssim']:.4f}"
        if "depth_max_abs" in metrics:
            reason += f", depth max Δ={metrics['depth_max_abs']:.3g}"
    else:
        reason = "; ".join(reasons)
    return Verdict(status=status, metrics=metrics, reason=reason, bad_mask=bad_mask,
                   error_map=e.error_map, depth_error_map=depth_error_map,
                   worst=_worst_channel(e.strict_bad, e.error_map, e.diff, e.tol, e.nearest, e.channel_excess)
                   if policy.check_color else None)


@dataclass
class _ColorErrors:
    """Each pixel's distance to its nearest candidate, against the tolerance (judge's working set)."""
    diff: np.ndarray             # (K, H, W, 4) |got − candidate|, inf where got is not finite
    tol: np.ndarray              # (H, W, 4)
    nearest: np.ndarray          # (H, W) the candidate closest to passing
    channel_excess: np.ndarray   # (H, W, 4) over the tolerance, nearest candidate
    error_map: np.ndarray        # (H, W) smallest max-channel error over the candidates
    strict_bad: np.ndarray
    relaxed_bad: np.ndarray
    ambiguous: np.ndarray
    finite: np.ndarray           # (H, W, 4)


def _color_errors(expectation: Expectation, got, ideal, policy: Policy) -> _ColorErrors:
    h, w = ideal.shape[:2]
    cands = _candidates(expectation.color_candidates, ideal, (h, w, 4), "color_candidates")
    tol = _tolerance(expectation.color_tolerance, (h, w, 4))
    if policy.color_extra_steps and expectation.color_step is not None:
        tol = tol + policy.color_extra_steps * expectation.color_step
    ambiguous = (np.zeros((h, w), bool) if expectation.ambiguous is None
                 else np.broadcast_to(np.asarray(expectation.ambiguous, bool), (h, w)))
    finite = np.isfinite(got)
    diff = np.abs(got[None] - cands)                                     # (K, H, W, 4)
    diff = np.where(finite[None], diff, np.inf)
    over = diff - tol[None]                                              # (K, H, W, 4)
    nearest = over.max(axis=-1).argmin(axis=0)
    channel_excess = np.take_along_axis(over, nearest[None, ..., None], axis=0)[0]   # (H, W, 4)
    excess = channel_excess.max(axis=-1)                                 # (H, W) over the tolerance
    error_map = diff.max(axis=-1).min(axis=0)
    error_map = np.where(np.isfinite(error_map), error_map, NONFINITE_ERROR)
    return _ColorErrors(diff=diff, tol=tol, nearest=nearest, channel_excess=channel_excess, error_map=error_map,
                        strict_bad=~(excess <= policy.color_strict_extra + COLOR_EPSILON),
                        relaxed_bad=~(excess <= policy.color_relaxed_extra + COLOR_EPSILON),
                        ambiguous=ambiguous, finite=finite)


def _color_metrics(expectation: Expectation, got, ideal, e: _ColorErrors, policy: Policy) -> dict:
    n = e.error_map.size
    metrics = {
        "pixels": n,
        "bad_pixels": int(e.strict_bad.sum()),
        "bad_fraction": float(e.strict_bad.sum() / n),
        "relaxed_bad_pixels": int(e.relaxed_bad.sum()),
        "relaxed_bad_fraction": float(e.relaxed_bad.sum() / n),
        "nonfinite_pixels": int((~e.finite.all(axis=-1)).sum()),
        "ambiguous_fraction": float(e.ambiguous.sum() / n),
        "max_abs": float(e.error_map.max()),
        "mean_abs": float(e.error_map.mean()),
    }
    area = (expectation.info or {}).get("area_coverage")
    if area:       # the reference's k×k sample coverage against the exact area (supersampled scenes)
        metrics["coverage_grid_error"] = area["mean_abs"]
    clean = np.where(e.finite, got, 0.0)
    metrics["ssim"] = ssim(ideal[..., :3], clean[..., :3])
    metrics["psnr"] = psnr(ideal[..., :3], clean[..., :3])
    if policy.flip:
        value = flip_mean(ideal[..., :3], clean[..., :3])
        if value is not None:
            metrics["flip"] = value
    return metrics


def _judge_color(expectation: Expectation, got, e: _ColorErrors, policy: Policy, metrics, statuses, reasons) -> None:
    """The colour tiers, the bias sums and the SSIM floor, appended to statuses and reasons."""
    unforgiven = e.relaxed_bad & ~_forgivable(expectation, policy, e.error_map.shape)
    status = _tier(e.strict_bad, e.relaxed_bad, policy.strict_bad_fraction, policy.relaxed_bad_fraction, unforgiven)
    statuses.append(status)
    if status != "pass":
        reasons.append(_describe("", e.strict_bad, e.relaxed_bad, e.error_map, status,
                                 policy.color_relaxed_extra, fmt="{:.3g}",
                                 channels=~(e.channel_excess <= policy.color_strict_extra + COLOR_EPSILON))
                       + _unforgiven_note(unforgiven, e.relaxed_bad, policy))
    if policy.check_bias:
        metrics.update(bias_sums(expectation, got, ~e.ambiguous & ~e.strict_bad & e.finite.all(axis=-1)))
    if policy.ssim_min is not None and metrics["ssim"] < policy.ssim_min:
        statuses.append("fail")
        reasons.append(f"SSIM {metrics['ssim']:.4f} < {policy.ssim_min}")


def _judge_depth_buffer(expectation: Expectation, frame: Frame, policy: Policy, metrics, statuses, reasons,
                        bad_mask):
    """The depth tiers (statuses, reasons, metrics and bad_mask updated); the depth error map or None."""
    h, w = bad_mask.shape
    n = h * w
    d = None if frame.depth is None else _judge_depth(expectation, np.asarray(frame.depth), (h, w), policy)
    if d is None:
        statuses.append("fail")
        reasons.append("no depth buffer read back, but the feature checks depth" if frame.depth is None
                       else f"depth shape {tuple(np.shape(frame.depth))} != expected {(h, w)}")
        metrics.update(depth_bad_pixels=n, depth_bad_fraction=1.0, depth_relaxed_bad_pixels=n,
                       depth_max_abs=1.0, depth_mean_abs=1.0)
        bad_mask[:] = True
        return None
    d_strict, d_relaxed, depth_error_map = d
    metrics.update(depth_bad_pixels=int(d_strict.sum()), depth_bad_fraction=float(d_strict.sum() / n),
                   depth_relaxed_bad_pixels=int(d_relaxed.sum()), depth_max_abs=float(depth_error_map.max()),
                   depth_mean_abs=float(depth_error_map.mean()))
    status = _tier(d_strict, d_relaxed, 0.0, policy.depth_relaxed_bad_fraction)
    statuses.append(status)
    if status != "pass":
        reasons.append(_describe("depth: ", d_strict, d_relaxed, depth_error_map, status,
                                 policy.depth_relaxed_extra, fmt="{:.3g}"))
    bad_mask |= d_strict
    return depth_error_map


def _worst_channel(strict_bad, error_map, diff, tol, nearest, channel_excess):
    """The bad pixel and channel furthest beyond their tolerance (nearest candidate): by how much a
    frame breaks its bound, which the largest Δ of the reason need not show."""
    if not strict_bad.any():
        return None
    over = np.where(strict_bad, np.nan_to_num(channel_excess.max(axis=-1), nan=np.inf), -np.inf)
    row, col = np.unravel_index(int(np.argmax(over)), strict_bad.shape)
    k, ch = int(nearest[row, col]), int(np.argmax(channel_excess[row, col]))
    measured = float(diff[k, row, col, ch])
    return {"pixel": [int(col), int(row)], "channel": CHANNELS[ch],
            "measured": measured if math.isfinite(measured) else NONFINITE_ERROR,
            "bound": float(tol[row, col, ch])}


def _judge_depth(expectation, got, hw, policy):
    if got.shape != hw:
        return None
    ideal = np.asarray(expectation.depth, dtype=np.float64)
    cands = expectation.depth_candidates
    cands = ideal[None] if cands is None else np.asarray(cands, dtype=np.float64)
    if cands.ndim == 2:
        cands = cands[None]
    tol = (np.zeros(hw) if expectation.depth_tolerance is None
           else np.broadcast_to(np.asarray(expectation.depth_tolerance, np.float64), hw))
    got = got.astype(np.float64)
    diff = np.abs(got[None] - cands)
    diff = np.where(np.isfinite(got)[None], diff, np.inf)
    excess = (diff - tol[None]).min(axis=0)
    err = diff.min(axis=0)
    err = np.where(np.isfinite(err), err, NONFINITE_ERROR)
    strict = ~(excess <= policy.depth_strict_extra + DEPTH_EPSILON)
    relaxed = ~(excess <= policy.depth_relaxed_extra + DEPTH_EPSILON)
    return strict, relaxed, err


def _candidates(cands, ideal, shape, name):
    if cands is None:
        return ideal[None]
    cands = np.asarray(cands, dtype=np.float64)
    if cands.shape == shape:
        cands = cands[None]
    if cands.ndim != 4 or cands.shape[1:] != shape:
        raise ValueError(f"expectation.{name} must be (K, {shape[0]}, {shape[1]}, 4), got {cands.shape}")
    return cands


def _tolerance(tol, shape):
    if tol is None:
        return np.zeros(shape)
    return np.broadcast_to(np.asarray(tol, dtype=np.float64), shape)


def _tier(strict_bad, relaxed_bad, strict_fraction, relaxed_fraction, unforgiven=None):
    """pass / warn / fail; `unforgiven` pixels beyond the relaxed tier fail whatever the fraction."""
    n = strict_bad.size
    if strict_bad.sum() <= math.floor(strict_fraction * n):
        return "pass"
    if unforgiven is not None and unforgiven.any():
        return "fail"
    if relaxed_bad.sum() <= math.floor(relaxed_fraction * n):
        return "warn"
    return "fail"


def _forgivable(expectation, policy, hw):
    """(H, W) pixels the relaxed tier's bad-pixel allowance may forgive (Policy.steep_sensitivity)."""
    if policy.steep_sensitivity is None:
        return np.ones(hw, bool)
    sens = expectation.color_sensitivity
    if sens is None:
        return np.zeros(hw, bool)       # no sensitivity map: nothing is known to be steep
    sens = np.broadcast_to(np.asarray(sens, np.float64), hw + (4,))
    return np.any(sens >= policy.steep_sensitivity, axis=-1)


def _unforgiven_note(unforgiven, relaxed_bad, policy):
    """Reason suffix when the bad-pixel allowance would have forgiven the pixels but some are not steep."""
    n = int(unforgiven.sum())
    if not n or relaxed_bad.sum() > math.floor(policy.relaxed_bad_fraction * relaxed_bad.size):
        return ""
    return f", {n} of them not steep (the allowance forgives only steep highlight pixels)"


def _describe(prefix, strict_bad, relaxed_bad, error_map, status, relaxed_extra, fmt, channels=None):
    """One line: how many bad pixels, the worst one, and (colour) which channels are off.

    channels: (H, W, 4) bool, the channels of each pixel beyond the tolerance of its nearest
    candidate. A renderer that writes alpha 0 is bad on every pixel through alpha alone; the
    reason says so rather than leaving the reader to guess from a Δ of 1.
    """
    n = strict_bad.size
    nb = int(strict_bad.sum())
    masked = np.where(strict_bad, error_map, -1.0)
    row, col = np.unravel_index(int(np.argmax(masked)), masked.shape)
    worst_err = fmt.format(float(error_map[row, col]))
    text = f"{prefix}{nb} bad pixel{'s' if nb != 1 else ''} ({100 * nb / n:.2f}%), worst Δ={worst_err} at ({col},{row})"
    if channels is not None:
        at = ",".join(c for c, off in zip(CHANNELS, channels[row, col]) if off)
        counts = {c: int(k) for c, k in zip(CHANNELS, (channels & strict_bad[..., None]).sum(axis=(0, 1))) if k}
        listed = ", ".join(f"{c} {k}" for c, k in counts.items())
        text += f" in {at}" + (f" (only alpha is off: {listed})" if list(counts) == ["A"] else f" (off in {listed})")
    if status == "warn":
        text += f", within the relaxed tier (+{relaxed_extra:.3g})"
    else:
        nr = int(relaxed_bad.sum())
        text += f", {nr} beyond the relaxed tier (+{relaxed_extra:.3g})"
    return text


def _mismatch(h, w, text):
    n = h * w
    metrics = {
        "pixels": n, "bad_pixels": n, "bad_fraction": 1.0, "relaxed_bad_pixels": n,
        "relaxed_bad_fraction": 1.0, "nonfinite_pixels": 0, "ambiguous_fraction": 0.0,
        "max_abs": NONFINITE_ERROR, "mean_abs": NONFINITE_ERROR, "ssim": 0.0, "psnr": 0.0,
        "shape_mismatch": True,
    }
    return Verdict(status="fail", metrics=metrics, reason=text, bad_mask=np.ones((h, w), bool),
                   error_map=np.full((h, w), NONFINITE_ERROR))


# ---------------------------------------------------------------- bias

def bias_sums(expectation, got, usable) -> dict:
    """Per channel (R, G, B, A): the decided pixels of this example, their signed error sum in
    steps and the Σ R_g² of the Hoeffding bound (see the bias constants above).

    `usable` (H, W): unambiguous, finite, not bad. Returns {} when the target has no fixed-point
    colour step or the expectation no exact colour (nothing to measure bias against).
    """
    step = getattr(expectation, "color_step", None)
    exact = getattr(expectation, "color_exact", None)
    if step is None or exact is None:
        return {}
    ideal = np.asarray(expectation.color, np.float64)
    exact = np.asarray(exact, np.float64)
    sens = expectation.color_sensitivity
    sens = np.zeros_like(exact) if sens is None else np.broadcast_to(np.asarray(sens, np.float64), exact.shape)
    tol = _tolerance(expectation.color_tolerance, exact.shape)
    x = exact / step
    tie = np.abs(x - np.floor(x) - 0.5) <= (sens + BIAS_TIE_MARGIN) / step
    # every legitimate alternative (the terminator decided the other way, a snapped edge) must
    # round to the ideal too, even where it is within tolerance and so not marked ambiguous
    cands = _candidates(expectation.color_candidates, ideal, ideal.shape, "color_candidates")
    agreed = np.all(np.abs(cands - ideal[None]) <= COLOR_EPSILON, axis=0)
    decided = usable[..., None] & agreed & (exact > 0.0) & (exact < 1.0) & ~tie
    # whole steps: an RGBA8 read-back is k/255 in float32, a few 1e-8 off the float64 k/255
    err = np.rint((np.where(decided, got, 0.0) - np.where(decided, ideal, 0.0)) / step)
    reach = np.floor(tol / step + 1e-6)                 # the largest error the pixel check admits
    level = np.clip(np.rint(ideal / step), 0, None).astype(np.int64)
    pixels, sums, range_sq = [], [], []
    for c in range(exact.shape[-1]):
        m = decided[..., c]
        pixels.append(int(m.sum()))
        sums.append(float(err[..., c][m].sum()))
        groups = np.bincount(level[..., c][m], weights=reach[..., c][m])
        range_sq.append(float(np.sum(groups ** 2)))
    return {"bias_pixels": pixels, "bias_sum": sums, "bias_range_sq": range_sq}


def bias_verdict(pixels, sums, range_sq) -> dict:
    """The bias verdict of per-channel totals (one example's, or a cell's summed over examples).

    A channel fails when |Σ e| > BIAS_ALLOWANCE·N + BIAS_Z·sqrt(Σ R_g²). Returns status
    ('pass' | 'fail', or None with no decided pixel), per-channel mean and bound in steps (None
    for a channel without decided pixels), the failing channels and a one-line reason.
    """
    means, bounds, failing = [], [], []
    for c, (n, total, q) in enumerate(zip(pixels, sums, range_sq)):
        if n <= 0:
            means.append(None)
            bounds.append(None)
            continue
        bound = BIAS_ALLOWANCE * n + BIAS_Z * math.sqrt(max(q, 0.0))
        means.append(total / n)
        bounds.append(bound / n)
        if abs(total) > bound:
            failing.append(c)
    if not any(n > 0 for n in pixels):
        status, reason = None, "no decided pixel"
    elif failing:
        status = "fail"
        parts = [f"{CHANNELS[c]} {means[c]:+.3f} (bound ±{bounds[c]:.3f}, {pixels[c]} px)" for c in failing]
        reason = "bias: mean signed error in 8-bit steps " + ", ".join(parts)
    else:
        status = "pass"
        worst_c = max((c for c in range(len(pixels)) if pixels[c] > 0), key=lambda c: abs(means[c]) / bounds[c])
        reason = f"bias ok: worst {CHANNELS[worst_c]} {means[worst_c]:+.3f} (bound ±{bounds[worst_c]:.3f})"
    return {"status": status, "mean": means, "bound": bounds, "pixels": list(pixels),
            "failing": [CHANNELS[c] for c in failing], "reason": reason}


# ---------------------------------------------------------------- image metrics

def flip_mean(reference: np.ndarray, test: np.ndarray) -> float | None:
    """Mean LDR-FLIP of two (H, W, 3) images in [0, 1] (0 = identical, 1 = maximal), or None
    when the optional `flip-evaluator` package is not installed."""
    try:
        import flip_evaluator
    except ImportError:
        return None
    ref = np.ascontiguousarray(np.clip(reference, 0.0, 1.0), dtype=np.float32)
    out = np.ascontiguousarray(np.clip(test, 0.0, 1.0), dtype=np.float32)
    return float(flip_evaluator.evaluate(ref, out, "LDR")[1])


def ssim(a: np.ndarray, b: np.ndarray) -> float:
    """Mean SSIM of two (H, W, C) images in [0, 1], Wang et al. settings, channels averaged.

    Images with a side shorter than the 11-tap Gaussian window use the same formula once over
    the whole image (global means, variances, covariance); identical images give 1.0.
    """
    a = np.asarray(a, np.float64)
    b = np.asarray(b, np.float64)
    if a.ndim == 2:
        a, b = a[..., None], b[..., None]
    if np.array_equal(a, b):
        return 1.0
    if min(a.shape[0], a.shape[1]) >= SSIM_WINDOW:
        from skimage.metrics import structural_similarity
        value = structural_similarity(a, b, gaussian_weights=True, sigma=SSIM_SIGMA,
                                      use_sample_covariance=False, data_range=SSIM_DATA_RANGE,
                                      channel_axis=-1, K1=SSIM_K1, K2=SSIM_K2)
        return float(value)
    return _global_ssim(a, b)


def _global_ssim(a, b):
    c1 = (SSIM_K1 * SSIM_DATA_RANGE) ** 2
    c2 = (SSIM_K2 * SSIM_DATA_RANGE) ** 2
    values = []
    for ch in range(a.shape[-1]):
        x, y = a[..., ch].ravel(), b[..., ch].ravel()
        mx, my = x.mean(), y.mean()
        vx, vy = x.var(), y.var()
        cxy = ((x - mx) * (y - my)).mean()
        values.append(((2 * mx * my + c1) * (2 * cxy + c2)) / ((mx * mx + my * my + c1) * (vx + vy + c2)))
    return float(np.mean(values))


def psnr(a: np.ndarray, b: np.ndarray) -> float:
    """PSNR in dB for data range 1, capped at PSNR_IDENTICAL_DB."""
    mse = float(np.mean((np.asarray(a, np.float64) - np.asarray(b, np.float64)) ** 2))
    if mse <= 0:
        return PSNR_IDENTICAL_DB
    return float(min(PSNR_IDENTICAL_DB, 10.0 * math.log10(SSIM_DATA_RANGE ** 2 / mse)))
