"""Every model parameter of ShearCellSpec can be set from `confsusp shear` (issue 21)."""

import json

import pytest

from hoomd_confsusp.cli import build_parser, main
from hoomd_confsusp.cli.shear import spec_from_args
from hoomd_confsusp.models import ShearCellSpec, Species


def spec_of(*argv) -> ShearCellSpec:
    return spec_from_args(build_parser().parse_args(["shear", *argv]))


def leaves(d, prefix=""):
    """{path: value} of the leaves of a state-point dict (lists indexed)."""
    out = {}
    items = enumerate(d) if isinstance(d, list) else d.items()
    for key, value in items:
        path = f"{prefix}{key}"
        if isinstance(value, dict | list):
            out |= leaves(value, path + ".")
        elif key != "type":
            out[path] = value
    return out


# one flag (with a value other than the default) per leaf of the state point;
# the integrator and protocol leaves of both of their types
FLAGS = {
    "gap": (["--gap", "3"], 3.0),
    "phi": (["--phi", "0.4"], 0.4),
    "Lx": (["--Lx", "12"], 12.0),
    "Lz": (["--Lz", "14"], 14.0),
    "seed": (["--seed", "5"], 5),
    "replica": (["--replica", "2"], 2),
    "frames_per_cycle": (["--frames-per-cycle", "7"], 7),
    "samples_per_cycle": (["--samples-per-cycle", "50"], 50),
    "species.0.name": (["--species", "L:1:1", "--species", "S:0.5:2"], "L"),
    "species.0.radius": (["--species", "S:0.5:2", "--species", "L:1:1"], 0.5),
    "species.0.number_fraction": (["--species", "L:1:3", "--species", "S:0.5:2"], 3.0),
    "species.0.polydispersity": (["--polydispersity", "0.1"], 0.1),
    "wall.kind": (["--wall", "smooth"], "smooth"),
    "wall.particle_diameter": (["--wall-diameter", "0.2"], 0.2),
    "wall.lattice": (["--wall-lattice", "triangular"], "triangular"),
    "wall.lubrication": (["--wall-lubrication"], True),
    "lubrication.viscosity": (["--viscosity", "2"], 2.0),
    "lubrication.h_min": (["--h-min", "0.001"], 0.001),
    "lubrication.h_max": (["--h-max", "0.5"], 0.5),
    "lubrication.gap_scale": (["--gap-scale", "mean_radius"], "mean_radius"),
    "lubrication.enabled": (["--no-lubrication"], False),
    "lubrication.form": (["--lubrication-form", "leading_order"], "leading_order"),
    "lubrication.overlapping": (["--overlapping-lubrication", "off"], "off"),
    "contact.law": (["--law", "hertzian"], "hertzian"),
    "contact.stiffness": (["--stiffness", "500"], 500.0),
    "protocol.gamma0": (["--gamma0", "0.5"], 0.5),
    "protocol.cycles": (["--cycles", "3"], 3.0),
    "protocol.analysed_cycles": (["--analysed-cycles", "2"], 2),
    "protocol.moving": (["--moving", "both"], "both"),
    "protocol.frequency": (["--frequency", "2"], 2.0),
    "protocol.strain_total": (["--steady", "--strain", "4"], 4.0),
    "protocol.analysed_strain": (["--steady", "--analysed-strain", "1.5"], 1.5),
    "integrator.max_displacement": (["--max-displacement", "0.002"], 0.002),
    "integrator.max_strain_step": (["--max-strain-step", "0.002"], 0.002),
    "integrator.self_drag": (["--self-drag", "0.3"], 0.3),
    "integrator.tolerance": (["--tolerance", "1e-6"], 1e-6),
    "integrator.solver": (["--solver", "cg"], "cg"),
    "integrator.stokes_number": (["--integrator", "inertial", "--stokes", "0.1"], 0.1),
    "integrator.safety": (["--integrator", "inertial", "--safety", "0.3"], 0.3),
}


def test_every_parameter_of_the_state_point_has_a_flag():
    variants = [spec_of(), spec_of("--steady", "--integrator", "inertial")]
    paths = set().union(*(leaves(s.to_dict()) for s in variants))
    paths = {p.replace("species.1.", "species.0.") for p in paths} - {"schema_version"}
    assert sorted(paths - set(FLAGS)) == []  # a parameter the command line cannot set


@pytest.mark.parametrize("path", sorted(FLAGS))
def test_each_flag_sets_its_parameter(path):
    argv, value = FLAGS[path]
    default = leaves(spec_of().to_dict()).get(path)
    got = leaves(spec_of(*argv).to_dict())[path]
    assert got == pytest.approx(value) if isinstance(value, float) else got == value
    assert got != default


def test_bidisperse_1_to_1_4_with_equal_volume_fractions():
    spec = spec_of("--bulk", "--size-ratio", "1.4", "--volume-ratio", "1")
    large, small = spec.species
    assert small.radius == pytest.approx(1 / 1.4)
    volume = [s.number_fraction * s.radius**3 for s in (large, small)]
    assert volume[0] == pytest.approx(volume[1])
    # the seed's default stays: radius 0.65 at a number ratio
    assert spec_of("--ratio", "3").species == (Species("A", 1.0, 1.0), Species("B", 0.65, 3.0))
    assert spec_of().species == (Species("A", 1.0, 1.0),)


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--ratio", "1", "--volume-ratio", "1"], "give one"),
        (["--species", "A:1:1", "--ratio", "1"], "drop --ratio"),
        (["--size-ratio", "1.4"], "--ratio or --volume-ratio"),
        (["--size-ratio", "0.7", "--ratio", "1"], "must exceed 1"),
    ],
)
def test_conflicting_species_flags_say_what_to_change(argv, message):
    with pytest.raises(ValueError, match=message):
        spec_of(*argv)


def test_print_spec_prints_the_full_model_and_runs_nothing(tmp_path, capsys):
    argv = ["--gap", "3", "--h-max", "0.3", "--lubrication-form", "leading_order"]
    out = tmp_path / "run"
    assert main(["shear", *argv, "--print-spec", "--out", str(out)]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed == spec_of(*argv).to_dict()
    assert ShearCellSpec.from_dict(printed) == spec_of(*argv)
    assert not out.exists()
    # without --print-spec the output folder is required
    assert main(["shear", *argv]) == 2
    assert "--out" in capsys.readouterr().err


def test_cli_and_api_share_the_self_drag_default_and_summary_records_it(tmp_path):
    # issue 15, bug 5: one default, defined once, for the CLI and both integrators
    from hoomd_confsusp import models

    assert models.DEFAULT_SELF_DRAG == 0.01
    assert models.Overdamped().self_drag == models.DEFAULT_SELF_DRAG
    assert models.Inertial().self_drag == models.DEFAULT_SELF_DRAG
    assert spec_of().integrator == models.Overdamped()
    assert spec_of("--integrator", "inertial").integrator == models.Inertial()
    # summary.json names the drag the run used
    out = tmp_path / "run"
    argv = ["shear", "--gap", "1.5", "--phi", "0.3", "--Lx", "5", "--Lz", "5", "--cycles",
            "0.05", "--max-displacement", "1e-2", "--max-strain-step", "1e-2",
            "--samples-per-cycle", "40", "--frames-per-cycle", "20", "--no-progress",
            "--out", str(out)]  # fmt: skip
    main(argv)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["self_drag"] == models.DEFAULT_SELF_DRAG
    assert summary["spec"]["integrator"]["self_drag"] == models.DEFAULT_SELF_DRAG
