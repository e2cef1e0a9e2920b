// The experimental conditions of Auerbach & Bongard (GECCO 2009, sections 3-4): regimes 1-4 and
// the sensor experiments a-i, as the sensors wired to the CTRNN, the starting pose, the target's
// starting distance and the mutation rate. docs/evolution.md lists each set. Plain values.
#pragma once

#include <string>
#include <vector>

#include "core/status.h"
#include "evolution/segmented_robot.h"

namespace bblib::evolution {

enum class SensorKind { kTouch, kDistance, kBackDistance, kAngle };

struct SensorSpec {
  std::string name;  // the CTRNN graph's INPUT node name, such as "touch_lff"
  SensorKind kind = SensorKind::kTouch;
  int index = 0;     // foot (leg) for touch/distance, motor for angles
};

struct TaskSetup {
  int regime = 2;               // 1..4
  char experiment = 0;          // 'a'..'i' or 0 (the regime's own sensors)
  std::vector<SensorSpec> sensors;
  bool front_raised = false;    // regime 1
  double start_distance = 0;    // m; regime 3 starts at 2 m
  double mutation_rate = 10.0 / 120.0;  // 10/288 in the sensor experiments
  RobotDimensions robot;
  double step = 0.01;           // s per time step (docs/evolution.md)

  std::vector<std::string> SensorNames() const;
  // "r2", "r4", "a".."i" (experiments run under regime 2's conditions).
  std::string Label() const;
};

// Regime 1..4 with experiment 'a'..'i' or 0; kInvalidArgument names the bad flag.
Result<TaskSetup> MakeTask(int regime, char experiment);

// The sensor values a reading gives, in the order of `sensors` (touch 0/1).
std::vector<double> SensorValues(const std::vector<SensorSpec>& sensors, const SensorReading& r);

}  // namespace bblib::evolution
