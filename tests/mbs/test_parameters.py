"""Bad input raises clear errors (issue #4, "Bad input"); parameters are replaceable."""

import dataclasses

import pytest

import rail_env
from rail_env.mbs.model import build_model, static_state
from rail_env.mbs.parameters import TrackParameters, VehicleParameters, passive_hunting_parameters


@pytest.mark.parametrize("name, value", [("carbody_mass", -1.0), ("wheelset_inertia_y", 0.0),
                                         ("k_primary_z", -5.0), ("c_secondary_y", -1.0),
                                         ("wheel_radius", 0.0), ("friction_coefficient", 0.0)])
def test_unphysical_vehicle_parameters_raise_naming_the_field(name, value):
    with pytest.raises(ValueError, match=name):
        dataclasses.replace(VehicleParameters(), **{name: value})


def test_unphysical_track_parameters_raise():
    with pytest.raises(ValueError, match="k_z"):
        TrackParameters(k_z=-1.0)
    with pytest.raises(ValueError, match="mass"):
        TrackParameters(mass=0.0)


def test_bump_stop_curve_validated():
    with pytest.raises(ValueError, match="bump_stop_curve"):
        VehicleParameters(bump_stop_curve=((0.03, 0.0), (0.025, 100.0)))


def test_speed_must_be_positive(coach):
    with pytest.raises(ValueError, match="speed"):
        static_state(coach, 1, speed=0.0)
    with pytest.raises(ValueError, match="speed_kmh"):
        rail_env.simulate("centred", speed_kmh=-10.0, duration=0.1)


def test_unknown_choices_list_the_allowed_values():
    with pytest.raises(ValueError, match="contact"):
        build_model(contact="exact")
    with pytest.raises(ValueError, match="scenario"):
        rail_env.simulate("zigzag", duration=0.1)
    with pytest.raises(ValueError, match="options"):
        rail_env.simulate("centred", duration=0.1, colour="red")
    with pytest.raises(ValueError, match="model"):
        rail_env.simulate("hunting", model="plastic", duration=0.1)


def test_derived_quantities_follow_replaced_values():
    p = dataclasses.replace(VehicleParameters(), carbody_mass=40_000.0)
    assert p.total_mass == pytest.approx(40_000 + 2 * 600 + 2 * 2615 + 4 * 1813)
    assert not passive_hunting_parameters().yaw_dampers
    f_lat, f_vert, f_roll = TrackParameters().frequencies()
    assert f_vert == pytest.approx(75.0, rel=0.01)  # the documented match to the elastic track
