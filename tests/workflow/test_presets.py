import dataclasses
import json

import pytest

from hoomd_confsusp.models import ShearCellSpec
from hoomd_confsusp.workflow import aggregate, presets


def test_reduced_preset_round_trips_and_has_bulk_references():
    specs = presets.get_preset("reduced")
    assert len({json_key(s) for s in specs}) == len(specs)  # all distinct
    for s in specs:
        assert ShearCellSpec.from_dict(s.to_dict()) == s
        assert s.to_dict()["schema_version"] >= 1
    # every series has exactly one bulk reference per replica
    series = {}
    for s in specs:
        series.setdefault(aggregate.series_key(s.to_dict()), []).append(s)
    assert len(series) == 4  # phi 0.52 r 0, phi 0.38, r 1, r 3
    for members in series.values():
        assert sum(m.bulk for m in members) == 1
        assert sum(not m.bulk for m in members) >= 2


def json_key(spec):
    import json

    return json.dumps(spec.to_dict(), sort_keys=True)


def test_seed_preset_covers_the_papers_study():
    specs = presets.get_preset("seed", replicas=1)
    main = [s for s in specs if s.phi == 0.52 and len(s.species) == 1 and not s.bulk]
    gaps = sorted(s.gap for s in main)
    assert gaps[0] == 2.0 and gaps[-1] == 20.0
    assert all(s.Lx == 60.0 and s.wall.particle_diameter == 0.1 for s in main)
    assert all(type(s.integrator).__name__ == "Inertial" for s in main)
    assert all(s.integrator.self_drag == 0.0 for s in main)  # pair forces only
    assert all(s.integrator.squeeze == "implicit" for s in main)  # affordable steps
    assert all(s.protocol.cycles == 10 and s.protocol.analysed_cycles == 1 for s in main)
    assert {s.phi for s in specs} == {0.38, 0.52}
    ratios = {round(s.species[1].number_fraction, 6) for s in specs if len(s.species) == 2}
    assert ratios == {1.0, 3.0}
    assert sum(s.bulk for s in specs) == 4


def test_seed_all_implicit_preset_is_the_seed_study_with_the_whole_lubrication_implicit():
    seed = presets.get_preset("seed", replicas=1)
    fast = presets.get_preset("seed_all_implicit", replicas=1)
    assert len(fast) == len(seed)
    for a, b in zip(seed, fast, strict=True):
        assert (b.integrator.squeeze, b.integrator.lubrication) == ("implicit", "implicit")
        assert dataclasses.replace(b, integrator=a.integrator) == a  # nothing else differs
    assert {json_key(s) for s in seed}.isdisjoint(json_key(s) for s in fast)  # new ids
    assert presets.stokesian_settings("seed_all_implicit") == presets.stokesian_settings("seed")


def test_replicas_multiply_and_differ_in_seed():
    one = presets.get_preset("reduced", replicas=1)
    two = presets.get_preset("reduced", replicas=2)
    assert len(two) == 2 * len(one)
    assert {s.seed for s in two} == {0, 1}


def test_unknown_preset_lists_the_known_ones():
    with pytest.raises(ValueError, match="unknown preset 'nope'.*reduced, seed"):
        presets.get_preset("nope")


def test_medium_preset_follows_the_issue_design():
    specs = presets.get_preset("medium")
    main = [s for s in specs if s.phi == 0.52 and len(s.species) == 1 and not s.bulk]
    gaps0 = sorted(s.gap for s in main if s.replica == 0)
    assert gaps0 == [2.0 + 0.25 * k for k in range(17)] + [7.0, 8.0, 10.0, 12.0]
    assert sorted(s.gap for s in main if s.replica == 1) == gaps0[:17]
    low = sorted(s.gap for s in specs if s.phi == 0.38 and not s.bulk)
    assert low == [2.5, 3.0, 3.5, 4.0, 5.0]
    for r in (1.0, 3.0):
        bi = [s for s in specs if len(s.species) == 2 and s.species[1].number_fraction == r]
        assert sorted(s.gap for s in bi if not s.bulk) == [2.5, 3.0, 4.0, 6.0]
        assert sum(s.bulk for s in bi) == 1
    # one bulk per series and replica: phi 0.52 (2 replicas), 0.38, r = 1, r = 3
    assert sum(s.bulk for s in specs) == 5
    assert all(s.protocol.analysed_cycles == 1 and s.protocol.cycles == 10 for s in specs)
    assert all(s.Lx == presets.MEDIUM_L for s in specs if not s.bulk)
    assert all(s.integrator.self_drag == presets.MEDIUM_SELF_DRAG for s in specs)
    sd = presets.stokesian_settings("medium")
    assert sd.method == "matrix_free" and sd.frames == 10
    assert sd.brownian["n_particles"] >= 500


def _key(spec) -> str:
    return json.dumps(spec.to_dict(), sort_keys=True)


def test_smooth_wall_control_series_differs_from_medium_only_in_the_wall():
    smooth = presets.get_preset("medium_smooth_walls")
    medium = {_key(s) for s in presets.get_preset("medium")}
    confined = [s for s in smooth if not s.bulk]
    assert sorted(s.gap for s in confined) == [2.0 + 0.25 * k for k in range(13)]
    assert all(s.wall.kind == "smooth" and s.wall.lubrication for s in confined)
    # with the seed's wall back, every confined job is a medium-study job
    for s in confined:
        assert _key(dataclasses.replace(s, wall=presets.SEED_WALL)) in medium
    # its bulk reference is the medium study's own phi = 0.52 bulk job (same state point)
    (bulk,) = [s for s in smooth if s.bulk]
    assert _key(bulk) in medium
    assert bulk.phi == 0.52 and len(bulk.species) == 1


def test_smooth_wall_series_takes_other_gaps():
    # the approach to the bulk: larger gaps, the same walls and the same bulk reference
    ext = presets.get_preset("medium_smooth_walls", gaps=(5.5, 6, 7, 8))
    confined = [s for s in ext if not s.bulk]
    assert sorted(s.gap for s in confined) == [5.5, 6.0, 7.0, 8.0]
    assert all(s.wall.kind == "smooth" for s in confined)
    base = {_key(s) for s in presets.get_preset("medium_smooth_walls") if s.bulk}
    assert {_key(s) for s in ext if s.bulk} == base
