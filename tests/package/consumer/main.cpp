// Uses what the stereonav package exports: the core pipeline (algo) on a made-up room, the PCD
// writer and reader (io), the fake CAN network (hal_fake) and the ODrive protocol's frame ids
// (hal_motor), the steady clock (hal). Prints one line and exits 0 when everything agrees.
#include <cstdio>
#include <string>

#include "stereonav/algo/cloud/point_cloud.h"
#include "stereonav/algo/pipeline/core_pipeline.h"
#include "stereonav/hal/clock.h"
#include "stereonav/hal/fake/fake_can_bus.h"
#include "stereonav/io/pcd.h"

int main(int argc, char** argv) {
  using namespace stereonav;
  const std::string pcd = argc > 1 ? argv[1] : "consumer.pcd";
  // A 4 x 4 m floor (robot frame, z = 0) with a 0.3 m box standing 2 m ahead.
  cloud::PointCloud room(200000);
  for (float x = 0.5f; x < 4.5f; x += 0.02f)
    for (float y = -2.f; y < 2.f; y += 0.02f) room.push_back(x, y, 0.f);
  for (float y = -0.15f; y < 0.15f; y += 0.01f)
    for (float z = 0.f; z < 0.3f; z += 0.01f) room.push_back(2.f, y, z);
  io::write_pcd(pcd, room.view(), io::PcdEncoding::kBinaryCompressed);
  cloud::PointCloud back(200000);
  io::read_pcd(pcd, back);

  pipeline::CoreConfig c;
  c.max_input_points = back.size();
  if (validate(c)) {
    std::fprintf(stderr, "consumer: the default core config does not validate\n");
    return 1;
  }
  pipeline::CorePipeline core(c);
  const Status s = core.process(back.view(), cloud::RigidTransform{});
  const pipeline::CoreFrame& f = core.frame();

  hal::FakeCanNetwork net;
  hal::FakeCanEndpoint& a = net.endpoint();
  hal::FakeCanEndpoint& b = net.endpoint();
  hal::CanFrame out;
  out.id = 0x0d;
  out.len = 1;
  a.send(out);
  hal::CanFrame in;
  const bool got = b.receive(in) == hal::CanStatus::kOk && in.id == 0x0d;
  const hal::SteadyClock clock;
  const bool ticking = clock.now_ns() > 0;

  std::printf("consumer: %zu points read back, status %d, floor %s, %u floor / %u obstacle voxels, CAN %s, clock %s\n",
              back.size(), static_cast<int>(s), f.floor.found ? "found" : "missing", f.split.floor_points,
              f.split.obstacle_points, got ? "ok" : "lost", ticking ? "ok" : "stopped");
  const bool ok = back.size() == room.size() && f.floor.found && f.split.obstacle_points > 0 && got && ticking;
  return ok ? 0 : 1;
}
