#include "bench/http_bench_library.h"

#include <chrono>
#include <cstdio>
#include <vector>

#include "protocol/json_codec.h"

namespace bblib::bench {

BenchServer::BenchServer(const std::string& db, SyncMode sync, std::size_t max_batch,
                         std::size_t threads, bool read_plain_requests) {
  ServiceOptions service;
  service.db = db;
  service.sync = sync;
  service.queue.max_batch = max_batch;
  auto opened = Service::Open(service, &metrics_);
  if (!opened.ok()) {
    std::fprintf(stderr, "http_bench: %s\n", opened.status().ToString().c_str());
    return;
  }
  service_ = std::move(opened).value();
  HttpOptions http;
  http.host = "127.0.0.1";
  http.port = 0;
  http.threads = threads;
  http.log_requests = false;
  http.read_plain_requests = read_plain_requests;
  http_ = std::make_unique<HttpServer>(service_.get(), &metrics_, http);
  auto port = http_->Bind();
  if (!port.ok()) {
    std::fprintf(stderr, "http_bench: %s\n", port.status().ToString().c_str());
    return;
  }
  thread_ = std::thread([this] { (void)http_->Serve(); });
  for (int i = 0; i < 500 && !http_->running(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  if (http_->running()) port_ = *port;
}

BenchServer::~BenchServer() { Stop(); }

void BenchServer::Stop() {
  if (http_) http_->Stop();
  if (thread_.joinable()) thread_.join();
  if (service_) service_->Stop();
}

std::int64_t BenchServer::Evaluations() {
  auto counts = service_->Count("hexapod");
  return counts.ok() ? counts->evaluations : -1;
}

double BenchServer::MeanBatch() const {
  // From the Prometheus text: bblib_group_commit_batch_size_sum / _count.
  std::string text = metrics_.Render();
  auto value = [&text](const std::string& name) {
    std::size_t at = text.find("\n" + name + " ");
    return at == std::string::npos ? 0.0 : std::atof(text.c_str() + at + name.size() + 2);
  };
  double count = value("bblib_group_commit_batch_size_count");
  return count > 0 ? value("bblib_group_commit_batch_size_sum") / count : 0;
}

namespace {

bool AddConfiguration(Service& service, const std::string& name, double speed) {
  auto behavior = DecodeBehaviorJson(
      R"({"name": "pattern_)" + name + R"(", "type": "parameter", "parameters": {"walking_speed":)"
      R"( {"SpeedX": )" + std::to_string(speed) + R"(, "LengthFactor": 0.5}}})");
  auto configuration = DecodeConfigurationJson(R"({"name": ")" + name +
                                               R"(", "merge_type": "wta", "behaviors": {"pattern_)" +
                                               name + R"(": 1}})");
  if (!behavior.ok() || !configuration.ok()) return false;
  auto put_behavior = service.PutBehavior("hexapod", *behavior);
  auto put_configuration = service.PutConfiguration("hexapod", *configuration);
  if (!put_behavior.ok() || !put_configuration.ok()) {
    std::fprintf(stderr, "http_bench: %s %s\n", put_behavior.status().ToString().c_str(),
                 put_configuration.status().ToString().c_str());
    return false;
  }
  return true;
}

std::string Experience(const std::string& id, const std::string& configuration,
                       double step_hazard, double slope_x, double slope_y, double roughness,
                       double velocity_x) {
  char text[1024];
  std::snprintf(text, sizeof(text),
                R"({"experience_id": "%s", "configuration": "%s", "setup": "sim", )"
                R"("source": "bench", "outcome": "ok", "state": {"step_hazard": %.4f, )"
                R"("slope_x": %.4f, "slope_y": %.4f, "roughness": %.4f}, "performance": )"
                R"({"velocity_x": {"mean": %.3f, "std": 3.1}, "velocity_y": 1, "turn_rate": 0, )"
                R"("body_height": 250, "body_width": 890, "ssm": 140, "dsa": 20, "epd": 0.73, )"
                R"("power": 119, "body_vibration": 4}})",
                id.c_str(), configuration.c_str(), step_hazard, slope_x, slope_y, roughness,
                velocity_x);
  return text;
}

}  // namespace

bool AddWalkConfiguration(BenchServer& server) {
  return AddConfiguration(server.service(), "walk", 50);
}

std::string ExperienceBody(const std::string& id, int connection, std::uint64_t seq) {
  return Experience(id, "walk", 0.04, -40.0 + 5.0 * (connection % 17), -1.0, 0.12,
                    40.0 + static_cast<double>(seq % 100));
}

bool BuildQueryLibrary(BenchServer& server, int configurations, int contexts) {
  static const Schema schema = ReferenceHexapodSchema();
  for (int k = 0; k < configurations; ++k) {
    std::string name = "config_" + std::to_string(k);
    if (!AddConfiguration(server.service(), name, 20.0 + 15.0 * k)) return false;
    // Distinct bins for i < 31 * 17 * 17: step_hazard (31 bins), slope_x (17), slope_y (17).
    std::string batch = R"({"experiences": [)";
    for (int i = 0; i < contexts; ++i) {
      if (i > 0) batch += ",";
      batch += Experience(name + "-" + std::to_string(i), name, -0.3 + 0.02 * (i % 31),
                          -40.0 + 5.0 * ((i / 31) % 17), -40.0 + 5.0 * (i / (31 * 17)),
                          0.1 * ((i + k) % 11), -150.0 + 30.0 * k + (i % 7));
    }
    batch += "]}";
    auto decoded = DecodeExperiencesJson(batch, schema);
    if (!decoded.ok()) {
      std::fprintf(stderr, "http_bench: %s\n", decoded.status().ToString().c_str());
      return false;
    }
    std::vector<ExperienceWrite> writes;
    for (auto& item : decoded->items) writes.push_back({std::move(item.experience), false, {}, {}});
    auto report = server.service().RecordExperiences("hexapod", std::move(writes));
    if (!report.ok()) {
      std::fprintf(stderr, "http_bench: %s\n", report.status().ToString().c_str());
      return false;
    }
  }
  return true;
}

std::string QueryBody() {
  return R"({"state": {"step_hazard": 0.1, "slope_x": {"value": 5, "weight": 0.5}, "slope_y": 0,)"
         R"( "roughness": 0.2}, "task": {"velocity_x": {"value": 150, "weight": 0.8}, "turn_rate":)"
         R"( {"value": 0, "weight": 1}, "velocity_y": {"value": 0, "weight": 0.2}, "dsa":)"
         R"( {"weight": 0.1}, "epd": {"weight": 0.1}}, "setups": ["sim", "real"], "prefer_real":)"
         R"( true, "k": 5, "min_relative_similarity": 0.0, "missing": "safe", "criticize": true,)"
         R"( "max_failure_rate": 0.2, "ballpark": "best", "seed": 7})";
}

}  // namespace bblib::bench
