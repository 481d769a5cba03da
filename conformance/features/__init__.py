"""The feature catalogue: one package per family, one module per § section of the lecture,
each feature with its § citation, directed cases, hypothesis strategy and judging policy.

    core/, robust/, texture/, fragment/, advanced/, compose/
                     the families; each package's __init__ is its table of features
    build.py         scene builders every family shares (meshes, draws, scenes, lights)
    strategies.py    small hypothesis strategies every family composes
    policies.py      the judging policies features choose from

Ids are a contract: the CLI, results and reports use them. docs/lecture.md lists every id by §
section. The catalogue builds scenes and nothing else: it
imports the contract and the judge's Policy, never a renderer (docs/architecture.md).
"""
from __future__ import annotations

import fnmatch
import importlib
from dataclasses import dataclass, field
from typing import Callable

from conformance import profiles
from conformance.judge import Policy


@dataclass(frozen=True)
class Feature:
    """A conformance feature.

    directed(size) -> list of (name, Scene): fixed scenes pinning the lecture's examples and
        the known hard cases, run before the generated ones.
    strategy(size) -> hypothesis SearchStrategy of Scene that really exercises the feature.
    min_drawn_pixels: a generated scene whose reference image differs from the cleared target
        on fewer pixels is not an example (it tests little); the harness renders the reference
        first and rejects it (judge.drawn_pixels), so strategies never estimate coverage
        themselves. Directed cases are never rejected: some pin "nothing is drawn".
    profile_policies: {profile name: Policy} for a profile whose policy of this feature is not the
        one the profile derives from `policy` (conformance.profiles; `policy` is `exact`'s).
    """
    id: str
    family: str
    section: str
    description: str
    policy: Policy
    directed: Callable
    strategy: Callable
    min_drawn_pixels: int = 0
    profile_policies: dict = field(default_factory=dict, hash=False, compare=False)

    def policy_for(self, profile: str) -> Policy:
        """How this feature is judged under a profile (conformance.profiles)."""
        if profile in self.profile_policies:
            return self.profile_policies[profile]
        return profiles.get(profile).derive(self.policy)


class UnknownFeature(LookupError):
    """A --features entry that names nothing; the message says which."""


# The families in catalogue order: each is a package conformance.features.FAMILY whose FEATURES
# table lists its features in order.
FAMILIES = ("core", "robust", "texture", "fragment", "advanced", "compose")

_REGISTRY: dict = {}


def _registry() -> dict:
    """{id: Feature} from the families' tables, in catalogue order (loaded once, on first use)."""
    if not _REGISTRY:
        loaded: dict = {}
        for family in FAMILIES:
            for feature in importlib.import_module(f"{__name__}.{family}").FEATURES:
                if feature.id in loaded:
                    raise ValueError(f"feature {feature.id!r} registered twice")
                loaded[feature.id] = feature
        _REGISTRY.update(loaded)
    return _REGISTRY


def all_features() -> list:
    return list(_registry().values())


def families() -> list:
    return sorted({f.family for f in all_features()}, key=lambda fam: [f.family for f in all_features()].index(fam))


def get(feature_id: str) -> Feature:
    try:
        return _registry()[feature_id]
    except KeyError:
        raise UnknownFeature(f"unknown feature {feature_id!r}") from None


def select(spec: str) -> list:
    """Features named by a comma-separated list of ids, shell patterns and family names.

    Keeps catalogue order; an entry that matches nothing is an error naming it.
    """
    feats = all_features()
    chosen = set()
    for raw in spec.split(","):
        entry = raw.strip()
        if not entry:
            continue
        hits = {f.id for f in feats if f.family == entry or fnmatch.fnmatchcase(f.id, entry)}
        if not hits:
            raise UnknownFeature(f"--features: {entry!r} matches no feature or family "
                                 f"(families: {', '.join(families())}; see `conformance list`)")
        chosen |= hits
    if not chosen:
        raise UnknownFeature("--features: empty feature list")
    return [f for f in feats if f.id in chosen]
