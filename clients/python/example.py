#!/usr/bin/env python3
"""Example: a robot reports step cycles to bblib and asks what to run next.

    python3 clients/python/example.py --server http://127.0.0.1:8080
"""

import argparse
import random
import sys
import os

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bblib import ApiError, Client  # noqa: E402

PATTERN = {"name": "handcrafted", "type": "parameter",
           "parameters": {"walking_speed": {"SpeedX": 50, "LengthFactor": 0.5, "LiftTime": 200,
                                            "ShiftTime": 1400, "TouchdownTime": 200,
                                            "PhaseShift": 0.0, "SwingAmplitude": 100},
                          "posture": {"BodyHeight": 0.25, "BodyShiftX": 0, "BodyLean": 0,
                                      "LegWidth": 0.42}}}
CONFIG = {"name": "handcrafted_walk", "merge_type": "wta", "behaviors": {"handcrafted": 1}}


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--server", default="http://127.0.0.1:8080")
    parser.add_argument("--token")
    parser.add_argument("--cycles", type=int, default=5)
    args = parser.parse_args()
    client = Client(args.server, token=args.token)
    print("library", client.health()["library"])
    client.put_behavior("hexapod", PATTERN)
    client.put_configuration("hexapod", CONFIG)
    rng = random.Random(1)
    for cycle in range(args.cycles):
        experience = {
            "experience_id": f"example-{cycle:06d}", "configuration": "handcrafted_walk",
            "setup": "sim", "source": "example", "outcome": "ok",
            "state": {"step_hazard": 0.0, "slope_x": rng.uniform(-2, 2), "slope_y": 0,
                      "roughness": 0.1},
            "performance": {"velocity_x": {"mean": 48 + rng.uniform(-2, 2), "std": 3},
                            "velocity_y": 0, "turn_rate": 0, "body_height": 250,
                            "body_width": 890, "ssm": 150, "dsa": 20, "epd": 0.7,
                            "power": 118, "body_vibration": 3}}
        report = client.record_experience("hexapod", experience)
        print("cycle", cycle, "evaluation n =", report["evaluations"][0]["n"])
    answer = client.query("hexapod", {
        "state": {"step_hazard": 0.0, "slope_x": 0, "slope_y": 0, "roughness": 0.1},
        "task": {"velocity_x": {"value": 50, "weight": 0.8}, "epd": {"weight": 0.1}}})
    if answer["choice"] is None:
        print("no choice:", answer.get("reason"))
    else:
        print("run", answer["choice"]["configuration"], "similarity", answer["similarity"])
    try:
        client.record_experience("hexapod", dict(experience, performance={}))
    except ApiError as error:
        print("refused as expected:", error.status, error.code, error.details)


if __name__ == "__main__":
    main()
