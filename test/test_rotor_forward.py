"""Forward flight, mu = 0.18, b = 4, twist -8.3 deg (the paper's Figs. 10-12)."""
import math

import numpy as np
import pytest

from lmt_core import Rotor, RotorConfig

MU = 0.18
THETA0 = math.radians(8.0)


def forward_config(**changes):
    base = dict(radius=1.0, blades=4, chord=0.0623 * math.pi / 4, twist=math.radians(-8.3),
                root_cutout=0.15, omega=100.0, segments=20, azimuth_step=math.radians(5),
                cells_per_radius=40, attenuation="constant")
    base.update(changes)
    return RotorConfig(**base)


def fly(rotor, revolutions):
    steps = int(round(rotor.config.steps_per_revolution))
    speed = MU * rotor.config.tip_speed
    return [rotor.run(steps, THETA0, hub_velocity=(speed, 0.0, 0.0)) for _ in range(revolutions)]


@pytest.mark.parametrize("attenuation", ["constant", "variable"])
def test_forward_flight_reaches_a_periodic_state(attenuation):
    revs = fly(Rotor(forward_config(attenuation=attenuation)), 12)
    thrust = [r.thrust.mean() for r in revs]
    assert abs(thrust[-1] / thrust[-2] - 1.0) < 0.005
    # and the b-per-rev thrust repeats revolution to revolution
    assert np.max(np.abs(revs[-1].thrust - revs[-2].thrust)) < 0.01 * thrust[-1]


@pytest.mark.parametrize("attenuation", ["constant", "variable"])
def test_inflow_is_larger_at_the_rear_of_the_disk(attenuation):
    rotor = Rotor(forward_config(attenuation=attenuation))
    fly(rotor, 10)
    steps = int(round(rotor.config.steps_per_revolution))
    speed = MU * rotor.config.tip_speed
    inflow = np.zeros((steps, 4, 20))
    azimuth = np.zeros((steps, 4))
    for j in range(steps):
        rotor.step(THETA0, hub_velocity=(speed, 0.0, 0.0))
        inflow[j] = rotor.inflow()
        azimuth[j] = rotor.blade_azimuths()
    x = rotor.stations()
    weight = np.broadcast_to(x, inflow.shape)          # annulus area ~ x dx
    rear = np.broadcast_to((np.cos(azimuth) > 0)[..., None], inflow.shape)
    mean_rear = np.sum(inflow * weight * rear) / np.sum(weight * rear)
    mean_front = np.sum(inflow * weight * ~rear) / np.sum(weight * ~rear)
    assert mean_rear > 1.1 * mean_front, (mean_rear, mean_front)


def test_tip_side_upwash_lowers_the_inflow_at_the_front():
    """Eq. (14): the upwash left outboard of preceding tips reaches the front of the disk."""
    def front_inflow(tip_upwash):
        rotor = Rotor(forward_config(tip_upwash=tip_upwash))
        fly(rotor, 8)
        steps = int(round(rotor.config.steps_per_revolution))
        speed = MU * rotor.config.tip_speed
        total = 0.0
        for _ in range(steps):
            rotor.step(THETA0, hub_velocity=(speed, 0.0, 0.0))
            az = rotor.blade_azimuths()
            total += rotor.inflow()[np.cos(az) < -0.5].sum()
        return total

    assert front_inflow(True) < front_inflow(False)


def test_field_is_left_behind_in_forward_flight():
    """The field is tied to the air: the disturbed air stays behind the moving hub."""
    rotor = Rotor(forward_config())
    fly(rotor, 6)
    image = rotor.field_image()
    geo = rotor.field_geometry()
    hub_row = int(round(geo["hub_row"]))
    per_r = int(round(rotor.config.radius / geo["cell_size"]))
    ahead = image[: hub_row - int(1.3 * per_r)]          # rows toward +x, beyond the disk
    behind = image[hub_row + int(1.3 * per_r):]
    assert np.abs(behind).mean() > 5 * np.abs(ahead).mean()


@pytest.mark.parametrize("mu", [0.1, 0.18, 0.3])
def test_pitt_peters_baseline_is_stable_in_forward_flight(mu):
    """The skewed-wake coupling keeps L positive definite: periodic, and lambda_c > 0 (Coleman)."""
    rotor = Rotor(forward_config(inflow_model="pitt_peters", cells_per_radius=8))
    steps = int(round(rotor.config.steps_per_revolution))
    speed = mu * rotor.config.tip_speed
    revs = [rotor.run(steps, THETA0, hub_velocity=(speed, 0.0, 0.0)) for _ in range(20)]
    assert abs(revs[-1].thrust.mean() / revs[-2].thrust.mean() - 1.0) < 0.005
    inflow = rotor.inflow()
    azimuth = rotor.blade_azimuths()
    rear = inflow[np.cos(azimuth) > 0.5].mean() if np.any(np.cos(azimuth) > 0.5) else None
    front = inflow[np.cos(azimuth) < -0.5].mean() if np.any(np.cos(azimuth) < -0.5) else None
    if rear is not None and front is not None:
        assert rear > front
