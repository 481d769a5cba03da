"""Judging profiles: which promise a backend's frame is held to (docs/spec.md, docs/policy.md).

- `exact` (the default): the pipeline as docs/spec.md fixes it — the top-left rule, the
  backend's declared subpixel precision, round(c·255), the bias verdict.
- `gl`: only what the OpenGL core specification (3.3 and 4.5) mandates for each feature
  (docs/spec.md, "What OpenGL allows"): any fill convention that gives a sample on a shared edge to
  exactly one of the two triangles (§14.6.1), any subpixel snapping with at least
  GL_MIN_SUBPIXEL_BITS bits, either of the two nearest fixed-point values (§2.3.5.2).

Every profile judges the same backend frame; only the reference's answer (how it is asked:
`Profile.precision`, `Profile.ties`) and the policy differ. A feature takes a profile's policy
from `Feature.profile_policies`, or else derives it from its `exact` policy here
(`Profile.derive`). Checks that are not a per-pixel comparison live here too: the exactly-once
check of a scene drawn in both orders (`ORDER_SWAP`), the levels of detail a backend says it
drew (`lod_mismatch`), and the rule a gl failure cites (`GL_RULES`, `Verdict.rule`). `for_feature`
gives a profile as it judges one feature: outside raster.* and depth.* with the tie candidates.
This module knows neither the reference nor a backend: it imports the contract and the judge.
"""
from __future__ import annotations

import fnmatch
from dataclasses import dataclass, replace
from typing import Callable

import numpy as np

from conformance.contract.expectation import Expectation
from conformance.contract.frame import Frame
from conformance.contract.precision import Precision
from conformance.judge import COLOR_EPSILON, Policy, Verdict, judge, worst

# GL's minimum of SUBPIXEL_BITS (implementation-dependent values table, GL 3.3 and 4.5 core): a
# GL implementation may snap window coordinates to a grid as coarse as 1/16 pixel.
GL_MIN_SUBPIXEL_BITS = 4
# §2.3.5.2 (4.5 core) "Conversion from Floating-Point to Normalized Fixed-Point": the stored
# value is one of the two nearest representable values, round to nearest preferred, not
# required. Half a step on top of the exact pipeline's half step accepts either neighbour.
GL_COLOR_CONVERSION_STEPS = 0.5

# A scene's meta key for the exactly-once check: its value is a whole number of pixels dx, and the
# columns [dx, 2·dx) of the target hold the triangles of the columns [0, dx) translated by dx and
# drawn in the reverse order, with the depth test off.
ORDER_SWAP = "order_swap_shift"


@dataclass(frozen=True)
class Profile:
    """One judging profile.

    ties: how the reference decides a sample exactly on an edge (reference ambiguity.TIE_RULES).
    min_subpixel_bits: the reference models snapping as coarse as this (None: as declared).
    derive: the profile's policy of a feature that names none, from the feature's exact policy.
    order_swap: whether a scene marked ORDER_SWAP is also checked for exactly-once coverage.
    """
    name: str
    description: str
    ties: str
    min_subpixel_bits: int | None
    derive: Callable[[Policy], Policy]
    order_swap: bool = False

    texture_latitude: str = "exact"
    cites: bool = False         # a failure names the specification's rule it breaks (GL_RULES)

    def precision(self, declared: Precision) -> Precision:
        """The precision the reference models for this profile: the backend's declared one, with
        subpixel snapping widened to what the profile allows, and texturing held to the profile's
        latitude (Precision.texture_latitude)."""
        if declared.texture_latitude != self.texture_latitude:
            declared = replace(declared, texture_latitude=self.texture_latitude)
        if self.min_subpixel_bits is None or declared.subpixel_bits <= self.min_subpixel_bits:
            return declared
        return replace(declared, subpixel_bits=self.min_subpixel_bits)


def _gl_policy(policy: Policy) -> Policy:
    """GL's allowances on top of a feature's exact policy: either nearest fixed-point value, and
    no bias verdict (a truncating conversion is one GL allows)."""
    return replace(policy, color_extra_steps=max(policy.color_extra_steps, GL_COLOR_CONVERSION_STEPS),
                   check_bias=False)


EXACT = Profile("exact", "the exact pipeline of docs/spec.md (top-left rule, declared subpixel bits, "
                "round(c·255), bias verdict)", ties="top-left", min_subpixel_bits=None, derive=lambda p: p)
GL = Profile("gl", "what the OpenGL core specification mandates (any fill convention that covers a "
             "shared edge's samples exactly once, >= 4 subpixel bits, either nearest fixed-point value)",
             ties="any", min_subpixel_bits=GL_MIN_SUBPIXEL_BITS, derive=_gl_policy, order_swap=True,
             texture_latitude="gl", cites=True)
PROFILES = {p.name: p for p in (EXACT, GL)}
DEFAULT = ("exact",)


# Features about rasterisation's own choices (which samples a triangle covers, which surface a
# depth test keeps): under every profile they judge a sample exactly on an edge by the profile's tie
# rule. Every other feature is about what a covered sample shows, so it takes the tie candidates
# ("any": the eight consistent conventions) under both profiles: a renderer with another tie rule
# fails raster.coverage, the most basic feature that explains it, and no fog or texture feature.
TIE_JUDGING_FEATURES = ("raster.", "depth.")


def for_feature(profile: Profile, feature_id: str | None) -> Profile:
    """The profile as it judges `feature_id`: outside TIE_JUDGING_FEATURES, with the tie candidates."""
    if feature_id is None or feature_id.startswith(TIE_JUDGING_FEATURES) or profile.ties == "any":
        return profile
    return replace(profile, ties="any")


@dataclass(frozen=True)
class Rule:
    """A sentence of the specification a gl failure rests on (docs/spec.md, "What OpenGL allows").

    features: fnmatch patterns of the features it governs; cite: specification and section (or
    extension and section); quote: the sentence, short, as looked up; source: where it was read."""
    features: tuple
    cite: str
    quote: str
    source: str


# First match wins. A feature with no OpenGL counterpart (the lecture's own methods) has no rule:
# `gl` judges it as `exact` does, and its failure accuses the suite's spec, not OpenGL.
GL_RULES = (
    Rule(("texture.anisotropic",), "ARB_texture_filter_anisotropic, additions to OpenGL 4.5 §8.14",
         "the anisotropic texture filtering scheme may only access texture mipmap levels between the "
         "texture's values for TEXTURE_BASE_LEVEL and TEXTURE_MAX_LEVEL, inclusive",
         "KhronosGroup/OpenGL-Registry extensions/ARB/ARB_texture_filter_anisotropic.txt"),
    Rule(("texture.mipmap", "texture.nearest", "texture.bilinear", "texture.wrap", "texture.volume",
          "texture.combine"), "OpenGL 1.1 §3.8.1 Texture Minification (4.5 core: §8.14)",
         "an implementation may approximate the ideal with a function subject to these conditions",
         "opengl.org glspec1.1 node83 (the 4.5 core text was not available)"),
    Rule(("blend.*",), "OpenGL 4.5 core §17.3.6 Blending",
         "If the color buffer is fixed-point, the components of the source and destination values "
         "and blend factors are each clamped to [0, 1]",
         "as quoted in Mesa src/compiler/nir/nir_lower_blend.c"),
    Rule(("raster.*", "mesh.*", "projection.*", "clip.*", "transform.*", "scenegraph.*", "robust.*"),
         "OpenGL 4.6 core §14.6.1 Basic Polygon Rasterization",
         "if two polygons lie on either side of a common edge … on which a fragment center lies, then "
         "exactly one of the polygons results in the production of the fragment",
         "as quoted from glspec46.core.pdf by a public course note; Vulkan states the same rule"),
    Rule(("depth.*",), "OpenGL 4.5 core §2.3.5.2 Conversion from Floating-Point to Normalized Fixed-Point",
         "allowed to write one of the two closest normalized integer representations (although round "
         "to nearest is preferred)", "as paraphrased with its section by ANGLE's WorkaroundsGL.h"),
)


def gl_rule(feature_id: str | None) -> Rule | None:
    """The rule a gl failure of `feature_id` rests on, or None where OpenGL has none."""
    for rule in GL_RULES:
        if feature_id and any(fnmatch.fnmatchcase(feature_id, pat) for pat in rule.features):
            return rule
    return None


def _cite(verdict: Verdict, feature_id: str | None) -> None:
    """Attach to a failing gl verdict the rule it breaks, the bound, the measured value, the pixel."""
    rule = gl_rule(feature_id)
    worst_px = verdict.worst or {}
    entry = {"cite": rule.cite if rule else "none: OpenGL has no rule here; judged by docs/spec.md",
             "quote": rule.quote if rule else "", **worst_px}
    verdict.rule = entry
    where = (f"; bound {worst_px['bound']:.3g}, measured {worst_px['measured']:.3g} in {worst_px['channel']} "
             f"at ({worst_px['pixel'][0]},{worst_px['pixel'][1]})") if worst_px else ""
    quote = f': "{rule.quote}"' if rule else ""
    verdict.reason = f"{verdict.reason} [gl rule: {entry['cite']}{quote}{where}]"


class UnknownProfile(ValueError):
    """A --profile entry that names no profile; the message says which."""


def parse(spec: str | None) -> tuple:
    """Profile names from a comma-separated list, in order (the first is the primary one)."""
    if spec is None:
        return DEFAULT
    names = [n.strip() for n in spec.split(",") if n.strip()]
    if not names:
        raise UnknownProfile("--profile: empty profile list")
    for name in names:
        if name not in PROFILES:
            raise UnknownProfile(f"--profile: unknown profile {name!r} (profiles: {', '.join(PROFILES)})")
    return tuple(dict.fromkeys(names))


def get(name: str) -> Profile:
    try:
        return PROFILES[name]
    except KeyError:
        raise UnknownProfile(f"unknown profile {name!r} (profiles: {', '.join(PROFILES)})") from None


def judge_as(profile: Profile, expectation: Expectation, frame: Frame, policy: Policy, meta: dict,
             feature_id: str | None = None) -> Verdict:
    """The judge's verdict under `profile`, with its checks beyond the pixel comparison; a failure
    under a profile that cites (gl) names the rule it breaks (Verdict.rule, and the reason)."""
    verdict = _judge_checks(profile, expectation, frame, policy, meta)
    if profile.cites and verdict.status == "fail":
        _cite(verdict, feature_id)
    return verdict


def _judge_checks(profile: Profile, expectation: Expectation, frame: Frame, policy: Policy, meta: dict) -> Verdict:
    verdict = judge(expectation, frame, policy)
    shift = meta.get(ORDER_SWAP) if isinstance(meta, dict) else None
    if profile.order_swap and isinstance(shift, int) and not verdict.metrics.get("shape_mismatch"):
        differ = order_swap_mismatch(expectation, frame, shift)
        verdict.metrics["order_swap_pixels"] = int(differ.sum())
        if differ.any():
            ys, xs = np.nonzero(differ)
            text = (f"exactly once: {int(differ.sum())} sample(s) differ between the two drawing orders, "
                    f"first at ({xs[0]},{ys[0]}) and ({xs[0] + shift},{ys[0]}) (drawn by both triangles of "
                    f"a shared edge, or by neither)")
            verdict.reason = text if verdict.status == "pass" else f"{verdict.reason}; {text}"
            verdict.status = worst(verdict.status, "fail")
            verdict.bad_mask = verdict.bad_mask.copy()
            verdict.bad_mask[:, :shift] |= differ
            verdict.bad_mask[:, shift:2 * shift] |= differ
    wrong_level = lod_mismatch(expectation, frame)
    if wrong_level:
        verdict.status, verdict.reason = "fail", f"{wrong_level}; image: {verdict.reason}"
    return verdict


def lod_mismatch(expectation: Expectation, frame: Frame) -> str:
    """Why the levels of detail a backend says it drew differ from the reference's, or "".

    A backend that draws LoD scenes reports its levels in Frame.info["lod_levels"] (docs/spec.md,
    "Level of detail"); one that reports none is judged on its image alone."""
    want = (expectation.info or {}).get("lod_levels")
    got = (frame.info or {}).get("lod_levels")
    if want is None or got is None or list(got) == list(want):
        return ""
    return f"LoD: drew levels {list(got)}, the rule selects {list(want)}"


def order_swap_mismatch(expectation: Expectation, frame: Frame, shift: int) -> np.ndarray:
    """(H, shift) True where the frame's two copies of an order-swapped scene differ by more than
    the reference's tolerance of both pixels: with the depth test off, a sample drawn exactly once
    shows its one owner in both orders, a sample drawn twice shows the later triangle of each order."""
    got = np.asarray(frame.color, np.float64)
    h, w = got.shape[:2]
    if shift <= 0 or 2 * shift > w:
        raise ValueError(f"{ORDER_SWAP} {shift} does not fit a target {w} wide")      # a catalogue bug
    tol = (np.zeros(got.shape) if expectation.color_tolerance is None
           else np.broadcast_to(np.asarray(expectation.color_tolerance, np.float64), got.shape))
    first, second = got[:, :shift], got[:, shift:2 * shift]
    allowed = tol[:, :shift] + tol[:, shift:2 * shift] + COLOR_EPSILON
    finite = np.isfinite(first).all(axis=-1) & np.isfinite(second).all(axis=-1)
    return ~finite | np.any(np.abs(first - second) > allowed, axis=-1)
