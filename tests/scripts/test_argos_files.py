#!/usr/bin/python3
"""The ARGoS files forage writes (the golden files of tests/data/argos/, which
tests/proto/argos_experiment_test.cpp keeps equal to what the code writes) are
well-formed XML carrying every attribute CPFA-ARGoS's controller and loop
functions read without a default, with the genome's USV in degrees, a
reproducible seed, the 2-D dynamics engine and no visualization (headless).
"""

import math
import os
import unittest
import xml.etree.ElementTree as ET

SOURCE = os.environ.get("FORAGE_SOURCE",
                        os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
GOLDEN = os.path.join(SOURCE, "tests/data/argos")

# What CPFA-ARGoS's Init functions read with GetNodeAttribute (no default).
GENOME_ATTRIBUTES = ["ProbabilityOfSwitchingToSearching", "ProbabilityOfReturningToNest",
                     "UninformedSearchVariation", "RateOfInformedSearchDecay",
                     "RateOfSiteFidelity", "RateOfLayingPheromone", "RateOfPheromoneDecay",
                     "PrintFinalScore"]
LOOP_SETTINGS = ["MaxSimTimeInSeconds", "MaxSimCounter", "VariableFoodPlacement", "OutputData",
                 "DrawIDs", "DrawTrails", "DrawTargetRays", "FoodDistribution", "FoodItemCount",
                 "NumberOfClusters", "ClusterWidthX", "ClusterLengthY", "FoodRadius",
                 "NestElevation", "NestRadius"]
CONTROLLER_SETTINGS = ["TargetDistanceTolerance", "TargetAngleTolerance", "FoodDistanceTolerance",
                       "NestDistanceTolerance", "NestAngleTolerance", "SearchStepSize",
                       "RobotForwardSpeed", "RobotRotationSpeed", "DestinationNoiseStdev",
                       "PositionNoiseStdev", "ResultsDirectoryPath"]
DEFAULT_USV_RADIANS = 0.1222  # the genome of the golden files: forage's default genome


def numbers(text):
    return [float(v) for v in text.split(",")]


class ArgosFiles(unittest.TestCase):
    def check_loop_functions(self, loop, nests):
        self.assertEqual(loop.get("label"), "CPFA_loop_functions")
        genome = loop.find("CPFA")
        self.assertIsNotNone(genome)
        self.assertEqual(sorted(genome.attrib), sorted(GENOME_ATTRIBUTES))
        self.assertEqual(genome.get("PrintFinalScore"), "1")
        self.assertAlmostEqual(float(genome.get("UninformedSearchVariation")),
                               math.degrees(DEFAULT_USV_RADIANS), places=9)
        settings = loop.find("settings")
        for name in LOOP_SETTINGS:
            self.assertIn(name, settings.attrib, name)
            float(settings.get(name))  # every one a number
        # Read as an unsigned integer: digits only ("1e+05" would be 1 s).
        self.assertTrue(settings.get("MaxSimTimeInSeconds").isdigit())
        positions = sorted(k for k in settings.attrib if k.startswith("NestPosition_"))
        self.assertEqual(positions, [f"NestPosition_{i}" for i in range(len(positions))])
        self.assertEqual(len(positions), nests if nests > 1 else 0)
        return settings

    def test_the_loop_functions_of_an_mpfa_setting(self):
        loop = ET.parse(os.path.join(GOLDEN, "mpfa_loop_functions.xml")).getroot()
        settings = self.check_loop_functions(loop, 4)
        self.assertEqual(settings.get("FoodDistribution"), "2")  # power law
        self.assertEqual(settings.get("FoodItemCount"), "256")
        centres = sorted(tuple(numbers(settings.get(f"NestPosition_{i}"))) for i in range(4))
        self.assertEqual(centres, [(-3.75, -3.75), (-3.75, 3.75), (3.75, -3.75), (3.75, 3.75)])

    def check_experiment(self, name, robots, nests, length, seed):
        root = ET.parse(os.path.join(GOLDEN, name)).getroot()
        self.assertEqual(root.tag, "argos-configuration")
        experiment = root.find("framework/experiment")
        self.assertEqual(float(experiment.get("length")), length)
        self.assertGreaterEqual(int(experiment.get("ticks_per_second")), 2)
        self.assertEqual(int(experiment.get("random_seed")), seed)
        controller = root.find("controllers/CPFA_controller")
        self.assertEqual(controller.get("id"), "CPFA")
        for device in ("actuators/differential_steering", "sensors/footbot_proximity",
                       "sensors/positioning"):
            self.assertIsNotNone(controller.find(device), device)
        self.assertEqual(sorted(controller.find("params/settings").attrib),
                         sorted(CONTROLLER_SETTINGS))
        self.check_loop_functions(root.find("loop_functions"), nests)
        arena = root.find("arena")
        width = numbers(arena.get("size"))[0]
        self.assertEqual(width, 15)
        # No walls, as CPFA-ARGoS's example experiment and these configs (no model.walls).
        walls = arena.findall("box")
        self.assertEqual(len(walls), 0)
        for wall in walls:  # inside the arena, so the forage range is forage's
            x, y, _ = numbers(wall.find("body").get("position"))
            sx, sy, _ = numbers(wall.get("size"))
            self.assertLessEqual(abs(x) + sx / 2, width / 2 + 1e-12)
            self.assertLessEqual(abs(y) + sy / 2, width / 2 + 1e-12)
        placed = 0
        for block in arena.findall("distribute"):
            entity = block.find("entity")
            self.assertEqual(entity.find("foot-bot/controller").get("config"), "CPFA")
            layout = [int(v) for v in block.find("position").get("layout").split(",")]
            self.assertLessEqual(int(entity.get("quantity")), layout[0] * layout[1])
            placed += int(entity.get("quantity"))
        self.assertEqual(placed, robots)
        self.assertEqual(len(arena.findall("distribute")), nests)
        self.assertEqual(root.find("physics_engines/dynamics2d").get("id"), "dyn2d")
        self.assertIsNotNone(root.find("media"))
        visualization = root.find("visualization")
        self.assertTrue(visualization is None or len(visualization) == 0)

    def test_an_mpfa_experiment(self):
        self.check_experiment("mpfa_experiment.argos", robots=16, nests=4, length=600, seed=42)

    def test_a_cpfa_experiment(self):
        self.check_experiment("cpfa_experiment.argos", robots=6, nests=1, length=900, seed=7)


if __name__ == "__main__":
    unittest.main()
