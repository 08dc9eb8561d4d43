"""RocketPy's Barrowman estimates for three geometries, the reference for
tests/numerics/aero_geometry.rs (which compares tolplan's `from_geometry` aerodynamics with them).

Run: pip install rocketpy==1.13.0; python3 tests/data/make_barrowman_reference.py > tests/data/barrowman_reference.json

Each geometry is given once, in the JSON below, in tolplan's terms (stations in metres aft of the
nose tip); the script builds the same rocket in RocketPy with its nose-to-tail coordinates and the
origin at the nose tip, and records, at each Mach number, each surface's C_Nα (on the rocket's
reference area) and centre of pressure, the rocket's total C_Nα and centre of pressure, and the fin
sets' roll-forcing and roll-damping derivatives. Masses, inertia and the motor do not enter these
(RocketPy needs them to build a rocket; they are placeholders).
"""

import importlib.metadata
import json
import sys

import numpy as np
import rocketpy
from rocketpy import Rocket, SolidMotor

GEOMETRIES = json.loads(r"""
{
  "reference_122mm": {
    "reference_diameter_m": 0.122, "length_m": 2.87,
    "nose": {"shape": "conical", "length_m": 0.25},
    "transitions": [],
    "fins": [{"count": 4, "station_m": 2.72, "root_chord_m": 0.15, "tip_chord_m": 0.15, "span_m": 0.08,
              "sweep_length_m": 0.0, "thickness_m": 0.003, "cant_deg": 1.0}]
  },
  "four_fin_70mm": {
    "reference_diameter_m": 0.07, "length_m": 1.40,
    "nose": {"shape": "ogive", "length_m": 0.25},
    "transitions": [{"station_m": 1.35, "length_m": 0.05, "front_radius_m": 0.035, "aft_radius_m": 0.029}],
    "fins": [{"count": 4, "station_m": 1.23, "root_chord_m": 0.11, "tip_chord_m": 0.05, "span_m": 0.07,
              "sweep_length_m": 0.05, "thickness_m": 0.003, "cant_deg": 0.5}]
  },
  "three_fin_100mm": {
    "reference_diameter_m": 0.10, "length_m": 2.0,
    "nose": {"shape": "von_karman", "length_m": 0.40},
    "transitions": [],
    "fins": [{"count": 3, "station_m": 1.72, "root_chord_m": 0.25, "tip_chord_m": 0.10, "span_m": 0.12,
              "sweep_length_m": 0.15, "thickness_m": 0.005, "cant_deg": 0.0}]
  }
}
""")

MACH = [0.0, 0.3, 0.5, 0.7]

# RocketPy's nose-cone kinds for tolplan's shapes.
KIND = {"conical": "conical", "ogive": "ogive", "von_karman": "von karman", "elliptical": "elliptical"}


def build(g):
    radius = g["reference_diameter_m"] / 2
    motor = SolidMotor(
        thrust_source=1000.0, burn_time=1.0, dry_mass=1.0, dry_inertia=(0.1, 0.1, 0.01),
        nozzle_radius=radius / 2, grain_number=1, grain_density=1700.0, grain_outer_radius=radius * 0.8,
        grain_initial_inner_radius=radius * 0.2, grain_initial_height=g["length_m"] / 2,
        grain_separation=0.0, grains_center_of_mass_position=0.0, center_of_dry_mass_position=0.0,
        nozzle_position=0.0, coordinate_system_orientation="nozzle_to_combustion_chamber")
    rocket = Rocket(radius=radius, mass=10.0, inertia=(5.0, 5.0, 0.05), power_off_drag=0.5, power_on_drag=0.5,
                    center_of_mass_without_motor=g["length_m"] / 2, coordinate_system_orientation="nose_to_tail")
    rocket.add_motor(motor, position=g["length_m"])
    surfaces = {}
    surfaces["nose"] = rocket.add_nose(length=g["nose"]["length_m"], kind=KIND[g["nose"]["shape"]], position=0.0)
    for i, t in enumerate(g["transitions"]):
        surfaces[f"transitions[{i}]"] = rocket.add_tail(top_radius=t["front_radius_m"], bottom_radius=t["aft_radius_m"],
                                                        length=t["length_m"], position=t["station_m"])
    for i, f in enumerate(g["fins"]):
        surfaces[f"fins[{i}]"] = rocket.add_trapezoidal_fins(
            n=f["count"], root_chord=f["root_chord_m"], tip_chord=f["tip_chord_m"], span=f["span_m"],
            position=f["station_m"], cant_angle=f["cant_deg"], sweep_length=f["sweep_length_m"])
    return rocket, surfaces


def station(rocket, surface, name):
    """A surface's centre of pressure, m aft of the nose tip (its position plus its local cpz, in
    nose-to-tail coordinates with the origin at the tip)."""
    pos = [p for s, p in rocket.aerodynamic_surfaces if s is surface][0]
    return float(pos.z) + float(surface.cpz)


def main():
    out = {"rocketpy_version": importlib.metadata.version("rocketpy"), "mach": MACH, "geometries": {}}
    for key, g in GEOMETRIES.items():
        rocket, surfaces = build(g)
        rows = []
        for m in MACH:
            row = {"mach": m, "components": {}}
            for name, s in surfaces.items():
                row["components"][name] = {"cn_alpha_per_rad": float(s.clalpha(m)), "cp_station_m": station(rocket, s, name)}
                if name.startswith("fins"):
                    clf_delta, cld_omega, _ = s.roll_parameters
                    row["components"][name]["cl_delta_per_rad"] = float(clf_delta(m))
                    row["components"][name]["clp"] = -float(cld_omega(m))
            cn = sum(c["cn_alpha_per_rad"] for c in row["components"].values())
            row["cn_alpha_per_rad"] = cn
            row["cp_station_m"] = sum(c["cn_alpha_per_rad"] * c["cp_station_m"] for c in row["components"].values()) / cn
            row["rocketpy_total_cn_alpha_per_rad"] = float(rocket.total_lift_coeff_der(m))
            row["rocketpy_cp_position_m"] = float(rocket.cp_position(m))
            rows.append(row)
        out["geometries"][key] = {"geometry": g, "rows": rows}
    json.dump(out, sys.stdout, indent=1)
    print()


if __name__ == "__main__":
    main()
