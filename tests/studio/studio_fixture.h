// A real studio server on an ephemeral port over a fresh workspace, with a client pointed at it:
// the base of every studio API test.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <thread>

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
