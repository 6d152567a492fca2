// A real studio server on an ephemeral port over a fresh workspace, with a client pointed at it,
// and the JSON and training helpers the API tests share: the base of every studio API test.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "studio/http.h"
#include "studio/server.h"
#include "studio/workspace.h"
#include "test_support.h"

namespace choreo::test {

class StudioServerTest : public ::testing::Test {
 protected:
  // `prefix` keeps scratch folders of different suites apart; `read_timeout_s` bounds a reply.
  void start_server(StudioOptions options, const std::string& prefix, int read_timeout_s) {
    dir_ = scratch_dir(prefix + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    ws_ = Workspace::open(dir_);
    serve(std::move(options), read_timeout_s);
  }
  // A new server over the same workspace, as after a reload or a restart of the studio.
  void restart_server(StudioOptions options, int read_timeout_s) {
    server_->stop();
    thread_.join();
    serve(std::move(options), read_timeout_s);
  }
  void serve(StudioOptions options, int read_timeout_s) {
    options.port = 0;
    options.web_dist = dir_ + "/no-web-dist";
    server_ = std::make_unique<StudioServer>(*ws_, options);
    port_ = server_->bind();
    thread_ = std::thread([this] { server_->listen(); });
    client_ = std::make_unique<httplib::Client>("127.0.0.1", port_);
    client_->set_read_timeout(read_timeout_s);
  }
  // POSTs a JSON body and expects `expect_status`; the reply's JSON.
  nlohmann::json post(const std::string& path, const nlohmann::json& body, int expect_status) {
    auto res = client_->Post(path.c_str(), body.dump(), "application/json");
    EXPECT_TRUE(res) << path;
    if (!res) return {};
    EXPECT_EQ(res->status, expect_status) << path << ": " << res->body;
    return nlohmann::json::parse(res->body);
  }

  // Starts training and follows the job's event stream to its end; returns the final job and
  // the losses reported on the way.
  nlohmann::json train(const nlohmann::json& request, std::vector<double>* losses) {
    const nlohmann::json started = post("/api/train", request, 202);
    const int64_t job = started["job"]["id"];
    std::string stream;
    httplib::Client events("127.0.0.1", port_);
    events.set_read_timeout(600);
    auto res = events.Get(("/api/jobs/" + std::to_string(job) + "/events").c_str(),
                          [&](const char* data, size_t n) {
                            stream.append(data, n);
                            return true;
                          });
    EXPECT_TRUE(res);
    nlohmann::json end;
    size_t pos = 0;
    while ((pos = stream.find("event: ", pos)) != std::string::npos) {
      const size_t nl = stream.find('\n', pos);
      const std::string kind = stream.substr(pos + 7, nl - pos - 7);
      const size_t data = stream.find("data: ", nl);
      const size_t stop = stream.find("\n\n", data);
      const nlohmann::json payload = nlohmann::json::parse(stream.substr(data + 6, stop - data - 6));
      if (kind == "progress") losses->push_back(payload["loss"]);
      if (kind == "end") end = payload;
      pos = stop;
    }
    return end;
  }

  void TearDown() override {
    if (server_) server_->stop();
    if (thread_.joinable()) thread_.join();
  }

  std::string dir_;
  std::unique_ptr<Workspace> ws_;
  std::unique_ptr<StudioServer> server_;
  std::thread thread_;
  std::unique_ptr<httplib::Client> client_;
  int port_ = 0;
};

}  // namespace choreo::test
