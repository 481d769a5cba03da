"""Feature metadata for the reports, as plain dicts.

The reports need, per feature id: family, § section, description and the judging policy.
They take it as plain dicts (``write_html(out, features={...})``) or ask the registry through
``feature_metadata`` below, the one place that imports ``conformance.features``. A registry
that cannot be imported, or that lacks a feature (a results folder from another version of
the suite), is not an error: the feature keeps its id, a family guessed from the id's prefix
(the catalogue's grouping) and an empty section.
"""
from __future__ import annotations

# The catalogue's families by id prefix (docs/lecture.md lists the ids); only a fallback for features
# the registry does not know.
FAMILY_BY_PREFIX = {
    "mesh": "core", "transform": "core", "scenegraph": "core", "projection": "core", "clip": "core",
    "raster": "core", "depth": "core", "light": "core", "shade": "core",
    "texture": "texture",
    "fog": "fragment", "alpha": "fragment", "blend": "fragment", "stencil": "fragment",
    "shadow": "fragment", "aa": "fragment", "accum": "fragment",
    "bump": "advanced", "envmap": "advanced", "shader": "advanced", "lod": "advanced",
    "robust": "robust", "compose": "compose",
}
UNKNOWN_FAMILY = "other"


def family_order() -> tuple:
    """The families in the catalogue's order (conformance.features.FAMILIES), the one list of
    them; the fallback map's order when the registry cannot be imported."""
    try:
        from conformance import features
        return tuple(features.FAMILIES)
    except Exception:  # noqa: BLE001 - the registry is optional for reading results
        return tuple(dict.fromkeys(FAMILY_BY_PREFIX.values()))


def guess(feature_id: str) -> dict:
    """Metadata for a feature the registry does not know."""
    prefix = feature_id.split(".", 1)[0]
    return {"id": feature_id, "family": FAMILY_BY_PREFIX.get(prefix, UNKNOWN_FAMILY), "section": "",
            "description": "", "policy": None, "known": False}


def _policy_dict(policy):
    if policy is None:
        return None
    if isinstance(policy, dict):
        return dict(policy)
    try:
        return dict(policy.to_dict())
    except Exception:  # noqa: BLE001 - a policy we cannot read is shown as absent
        return None


def normalise(feature_id: str, meta) -> dict:
    """A feature's metadata from a dict or a Feature-like object, with every key present."""
    out = guess(feature_id)
    if meta is None:
        return out
    get = meta.get if isinstance(meta, dict) else (lambda k, d=None: getattr(meta, k, d))
    for key in ("family", "section", "description"):
        value = get(key, None)
        if value:
            out[key] = str(value)
    out["policy"] = _policy_dict(get("policy", None))
    out["known"] = True
    return out


def registry_features() -> list:
    """Every registered feature as a metadata dict, in catalogue order; [] when the registry
    cannot be imported."""
    try:
        from conformance import features
        found = features.all_features()
    except Exception:  # noqa: BLE001 - the registry is optional for reading results
        return []
    return [normalise(f.id, f) for f in found]


def feature_metadata(ids, given: dict | None = None) -> dict:
    """{id: metadata} for the ids, in display order (family order, then catalogue order).

    ``given`` (plain dicts keyed by id) wins; otherwise the registry; otherwise ``guess``.
    """
    ids = list(dict.fromkeys(ids))
    known = {} if given is not None else {m["id"]: m for m in registry_features()}
    catalogue_order = {fid: i for i, fid in enumerate(given or known)}
    metas = {}
    for fid in ids:
        if given is not None:
            metas[fid] = normalise(fid, given.get(fid))
        else:
            metas[fid] = known.get(fid) or guess(fid)
    seen = {fid: i for i, fid in enumerate(ids)}
    families = family_order()

    def order(fid):
        fam = metas[fid]["family"]
        fam_rank = families.index(fam) if fam in families else len(families)
        return fam_rank, fam, catalogue_order.get(fid, len(catalogue_order)), seen[fid]

    return {fid: metas[fid] for fid in sorted(ids, key=order)}
