"""The judging policies the catalogue's features choose from (docs/policy.md, "Policies of the
core family"); the thresholds themselves are the judge's (conformance/judge.py)."""
from __future__ import annotations

from conformance.judge import RELAXED_LIGHTING_EXTRA, RELAXED_LIT_BAD_FRACTION, STEEP_SENSITIVITY, Policy

GEOMETRY_POLICY = Policy(reasons=(
    "Geometry and coverage: the reference's tolerance and ambiguity map already hold the declared "
    "subpixel and vertex precision, so no bad pixel is allowed; the relaxed tier only forgives "
    "small colour drift (+3/255), never a wrongly covered pixel."))
INTERPOLATION_POLICY = Policy(reasons=(
    "Perspective-correct interpolation: the reference's sensitivity term covers declared "
    "arithmetic; colour drift up to 3/255 beyond it warns; affine interpolation errs by far more."))
DEPTH_POLICY = Policy(check_depth=True, reasons=(
    "Visibility: colour and the stored depth buffer are both checked; the reference marks depth "
    "ties under the format's resolution as ambiguous; relaxed depth tier = one d16 step."))
LIT_POLICY = Policy(color_relaxed_extra=RELAXED_LIGHTING_EXTRA, relaxed_bad_fraction=RELAXED_LIT_BAD_FRACTION,
                    steep_sensitivity=STEEP_SENSITIVITY, reasons=(
    "Lighting: strict tier is the reference's tolerance (format step, declared shading ulps, "
    "sensitivity of steep highlights); the relaxed tier allows float32 pow/normalise drift up to "
    "6/255 as a warning, and beyond it at most 0.1% of pixels, only steep highlight pixels."))
TEXTURE_POLICY = Policy(flip=True, reasons=(
    "Texturing: the reference's tolerance is every colour the backend's declared texture precision "
    "allows (its derivative method, LOD, texel-position and blend-weight bits, as dEQP's lookup "
    "verifier), so no bad pixel is allowed; the relaxed tier forgives drift up to 3/255 beyond it. "
    "Wrong level selection, affine coordinates or wrap modes move pixels by far more."))
FRAGMENT_POLICY = Policy(reasons=(
    "Per-fragment operations and multipass: the reference decides every test exactly and carries "
    "what an 8-bit store may round either way (blended and accumulated layers, the alpha test's "
    "reference value) in its tolerance and ambiguity map, so no bad pixel is allowed; the relaxed "
    "tier only forgives small colour drift (+3/255)."))
FOG_POLICY = Policy(color_relaxed_extra=RELAXED_LIGHTING_EXTRA, relaxed_bad_fraction=RELAXED_LIT_BAD_FRACTION,
                    steep_sensitivity=STEEP_SENSITIVITY, reasons=(
    "Fog: the reference's tolerance holds float32 exp and the interpolated eye distance; lit fogged "
    "surfaces get the lighting policy's relaxed tier (float32 pow drift on steep highlights)."))
COMPOSE_POLICY = Policy(color_relaxed_extra=RELAXED_LIGHTING_EXTRA, relaxed_bad_fraction=RELAXED_LIT_BAD_FRACTION,
                        steep_sensitivity=STEEP_SENSITIVITY, flip=True, reasons=(
    "Composition: the reference's tolerance carries every stage's allowance through the chain (the "
    "texture lookup's range, float32 lighting and fog, what an 8-bit store rounds between blended or "
    "accumulated layers), so the strict tier allows no bad pixel; the relaxed tier is the lighting "
    "policy's (float32 pow drift, steep highlight pixels only), since most of these draws are lit. A "
    "stage out of order moves whole surfaces by far more."))
