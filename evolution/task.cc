#include "evolution/task.h"

namespace bblib::evolution {
namespace {

const char* kLegNames[kLegs] = {"lff", "rff", "lmf", "rmf", "lrf", "rrf"};

void AddBase(std::vector<SensorSpec>* s) {
  s->push_back({"touch_lff", SensorKind::kTouch, 0});
  s->push_back({"touch_rff", SensorKind::kTouch, 1});
  s->push_back({"dist_lff", SensorKind::kDistance, 0});
  s->push_back({"dist_rff", SensorKind::kDistance, 1});
  s->push_back({"dist_back", SensorKind::kBackDistance, 0});
}

void AddAngles(std::vector<SensorSpec>* s, char which) {
  switch (which) {
    case 'b':  // the two body joints (regime 4)
      s->push_back({"angle_body_front", SensorKind::kAngle, 12});
      s->push_back({"angle_body_rear", SensorKind::kAngle, 13});
      break;
    case 'c':  // front-left leg, both DOF
      s->push_back({"angle_lff_sagittal", SensorKind::kAngle, 0});
      s->push_back({"angle_lff_coronal", SensorKind::kAngle, 1});
      break;
    case 'd':  // middle-left leg
      s->push_back({"angle_lmf_sagittal", SensorKind::kAngle, 4});
      s->push_back({"angle_lmf_coronal", SensorKind::kAngle, 5});
      break;
    case 'e':  // rear-left leg
      s->push_back({"angle_lrf_sagittal", SensorKind::kAngle, 8});
      s->push_back({"angle_lrf_coronal", SensorKind::kAngle, 9});
      break;
    default:
      break;
  }
}

void AddRear(std::vector<SensorSpec>* s, SensorKind kind) {
  for (int l = 2; l < kLegs; ++l) {
    std::string prefix = kind == SensorKind::kTouch ? "touch_" : "dist_";
    s->push_back({prefix + kLegNames[l], kind, l});
  }
}

}  // namespace

std::vector<std::string> TaskSetup::SensorNames() const {
  std::vector<std::string> names;
  for (const auto& s : sensors) names.push_back(s.name);
  return names;
}

std::string TaskSetup::Label() const {
  return experiment != 0 ? std::string(1, experiment) : "r" + std::to_string(regime);
}

Result<TaskSetup> MakeTask(int regime, char experiment) {
  if (regime < 1 || regime > 4) {
    return InvalidArgument("--regime is 1, 2, 3 or 4", "/regime");
  }
  if (experiment != 0 && (experiment < 'a' || experiment > 'i')) {
    return InvalidArgument("--sensors is one of a..i", "/sensors");
  }
  TaskSetup t;
  t.regime = regime;
  t.experiment = experiment;
  AddBase(&t.sensors);
  if (experiment == 0) {
    t.front_raised = regime == 1;
    t.start_distance = regime == 3 ? 2.0 : 0.0;
    if (regime == 4) AddAngles(&t.sensors, 'b');
    return t;
  }
  // The sensor experiments follow regimes 2 and 4: flat start, target in front, 10/288.
  t.regime = 2;
  t.mutation_rate = 10.0 / 288.0;
  switch (experiment) {
    case 'a':
      break;
    case 'b': case 'c': case 'd': case 'e':
      AddAngles(&t.sensors, experiment);
      break;
    case 'f':
      for (char c : {'b', 'c', 'd', 'e'}) AddAngles(&t.sensors, c);
      break;
    case 'g':
      AddRear(&t.sensors, SensorKind::kTouch);
      break;
    case 'h':
      AddRear(&t.sensors, SensorKind::kDistance);
      break;
    case 'i':
      for (char c : {'b', 'c', 'd', 'e'}) AddAngles(&t.sensors, c);
      AddRear(&t.sensors, SensorKind::kTouch);
      AddRear(&t.sensors, SensorKind::kDistance);
      break;
    default:
      break;
  }
  return t;
}

std::vector<double> SensorValues(const std::vector<SensorSpec>& sensors, const SensorReading& r) {
  std::vector<double> v;
  v.reserve(sensors.size());
  for (const auto& s : sensors) {
    switch (s.kind) {
      case SensorKind::kTouch: v.push_back(r.touch[s.index] ? 1.0 : 0.0); break;
      case SensorKind::kDistance: v.push_back(r.distance[s.index]); break;
      case SensorKind::kBackDistance: v.push_back(r.back_distance); break;
      case SensorKind::kAngle: v.push_back(r.angle[s.index]); break;
    }
  }
  return v;
}

}  // namespace bblib::evolution
