// `nsr snapshot`, run in-process: writes a PNG of the requested size, rejects bad values.

#include "experiments/cli/snapshot_command.h"

#include <gtest/gtest.h>
#include <png.h>

#include <cstring>
#include <filesystem>
#include <sstream>

#include "experiments/cli/arguments.h"

namespace nsr::cli {
namespace {

TEST(SnapshotCommand, WritesPngOfTheRequestedSize) {
  const std::string path =
      (std::filesystem::path(::testing::TempDir()) / "snapshot_command_test.png").string();
  std::filesystem::remove(path);
  SnapshotArguments args;
  args.env = "FetchPush";
  args.seed = "2";
  args.camera = "front";
  args.size = "97x61";
  args.out = path;
  std::ostringstream out;
  EXPECT_EQ(run_snapshot_command(args, out), 0);
  EXPECT_EQ(out.str(), "wrote " + path + " (97x61)\n");

  png_image png;
  std::memset(&png, 0, sizeof(png));
  png.version = PNG_IMAGE_VERSION;
  ASSERT_TRUE(png_image_begin_read_from_file(&png, path.c_str())) << png.message;
  EXPECT_EQ(png.width, 97u);
  EXPECT_EQ(png.height, 61u);
  png_image_free(&png);
}

TEST(SnapshotCommand, RejectsBadValues) {
  std::ostringstream out;
  const auto run = [&](auto change) {
    SnapshotArguments args;
    args.env = "FetchReach";
    args.out = "unused.png";
    change(args);
    return run_snapshot_command(args, out);
  };
  EXPECT_THROW(run([](SnapshotArguments& a) { a.env = "FetchFly"; }), UsageError);
  EXPECT_THROW(run([](SnapshotArguments& a) { a.camera = "fisheye"; }), UsageError);
  EXPECT_THROW(run([](SnapshotArguments& a) { a.size = "640"; }), UsageError);
  EXPECT_THROW(run([](SnapshotArguments& a) { a.size = "0x10"; }), UsageError);
  EXPECT_THROW(run([](SnapshotArguments& a) { a.size = "10x-3"; }), UsageError);
  EXPECT_THROW(run([](SnapshotArguments& a) { a.seed = "-1"; }), UsageError);
  EXPECT_THROW(run([](SnapshotArguments& a) { a.out = ""; }), UsageError);
  EXPECT_FALSE(std::filesystem::exists("unused.png"));
}

}  // namespace
}  // namespace nsr::cli
