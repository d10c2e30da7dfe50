// Tests of io/atomic_file_writer: the target replaced only at commit(); an abandoned writer
// leaves the old file and no temporary; writes through file(), stream() and by name; a
// read-only folder and a file-size limit (in a forked child) refused with one line naming the
// file, the old file intact; unique temporary names; the naming scheme.

#include "io/atomic_file_writer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <linux/capability.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <set>
#include <stdexcept>
#include <string>

namespace nsr::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

// The text of the file at `path`.
std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Writes `text` to `path` plainly.
void write_text(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// The names of the entries of `folder`.
std::set<std::string> names_in(const fs::path& folder) {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(folder))
    names.insert(entry.path().filename().string());
  return names;
}

// What a forked child reported.
struct ChildReport {
  int exit_code = -1;   // 0: `work` threw, 1: it did not, 77: the fault cannot be set here
  std::string message;  // the exception's message (when it threw)
};

// Runs `work` in a forked child after `fault` (which returns false when the fault cannot be set
// here) and reports whether it threw and with what message.
ChildReport run_in_child(const std::function<bool()>& fault, const std::function<void()>& work) {
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0) return {};
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(pipe_fds[0]);
    if (!fault()) ::_exit(77);
    int code = 1;
    std::string message;
    try {
      work();
    } catch (const std::exception& error) {
      message = error.what();
      code = 0;
    }
    if (::write(pipe_fds[1], message.data(), message.size()) < 0) code = 2;
    ::_exit(code);
  }
  ::close(pipe_fds[1]);
  ChildReport report;
  char buffer[512];
  for (ssize_t n; (n = ::read(pipe_fds[0], buffer, sizeof buffer)) > 0;)
    report.message.append(buffer, std::size_t(n));
  ::close(pipe_fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (WIFEXITED(status)) report.exit_code = WEXITSTATUS(status);
  return report;
}

// A file-size limit of `bytes` for this process (SIGXFSZ ignored, so that a write past it fails
// with EFBIG as a full disk fails with ENOSPC).
bool limit_file_size(rlim_t bytes) {
  ::signal(SIGXFSZ, SIG_IGN);
  const rlimit limit{bytes, bytes};
  return ::setrlimit(RLIMIT_FSIZE, &limit) == 0;
}

// Drops root's override of file permissions (CAP_DAC_OVERRIDE, CAP_DAC_READ_SEARCH) from this
// process, then checks that `read_only_folder` refuses a new file; false if it does not.
bool respect_permissions(const fs::path& read_only_folder) {
  if (::geteuid() == 0) {
    __user_cap_header_struct header{_LINUX_CAPABILITY_VERSION_3, 0};
    __user_cap_data_struct data[2] = {};
    if (::syscall(SYS_capget, &header, data) != 0) return false;
    data[0].effective &= ~((1u << CAP_DAC_OVERRIDE) | (1u << CAP_DAC_READ_SEARCH));
    if (::syscall(SYS_capset, &header, data) != 0) return false;
  }
  const fs::path probe = read_only_folder / "probe";
  std::FILE* file = std::fopen(probe.c_str(), "w");
  if (file == nullptr) return true;
  std::fclose(file);
  fs::remove(probe);
  return false;
}

// A fresh scratch folder per test.
class AtomicFileWriterTest : public ::testing::Test {
 protected:
  // Makes the folder, named after the test.
  void SetUp() override {
    folder_ = fs::temp_directory_path() /
              ("nsr_atomic_file_writer_test_" + std::to_string(::getpid()) + "_" +
               ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(folder_);
    fs::create_directories(folder_);
  }
  // Removes it (writable again first).
  void TearDown() override {
    fs::permissions(folder_, fs::perms::owner_all, fs::perm_options::add);
    fs::remove_all(folder_);
  }

  fs::path folder_;  // this test's scratch folder
};

// ---------------------------------------------------------------------------------------------
// Commit and abandon
// ---------------------------------------------------------------------------------------------

TEST_F(AtomicFileWriterTest, TheTargetIsReplacedOnlyAtCommit) {
  const fs::path target = folder_ / "progress.csv";
  write_text(target, "the old text\n");
  AtomicFileWriter writer(target);
  writer.stream() << "the new text, " << 42 << '\n';
  writer.stream().flush();
  std::fflush(writer.file());
  EXPECT_EQ(read_text(writer.temporary_path()), "the new text, 42\n");
  EXPECT_EQ(read_text(target), "the old text\n");
  EXPECT_EQ(writer.temporary_path().parent_path(), folder_);
  writer.commit();
  EXPECT_EQ(read_text(target), "the new text, 42\n");
  EXPECT_EQ(names_in(folder_), std::set<std::string>{"progress.csv"});
}

TEST_F(AtomicFileWriterTest, AnAbandonedWriterLeavesTheOldFileAndNoTemporary) {
  const fs::path target = folder_ / "checkpoint.ckpt";
  write_text(target, "the old checkpoint");
  {
    AtomicFileWriter writer(target);
    std::fputs("half a checkpoint", writer.file());
    writer.stream() << " and more";
    EXPECT_TRUE(fs::exists(writer.temporary_path()));
  }
  EXPECT_EQ(read_text(target), "the old checkpoint");
  EXPECT_EQ(names_in(folder_), std::set<std::string>{"checkpoint.ckpt"});
  {
    AtomicFileWriter writer(folder_ / "new.txt");  // no old file: none appears
  }
  EXPECT_EQ(names_in(folder_), std::set<std::string>{"checkpoint.ckpt"});
}

TEST_F(AtomicFileWriterTest, FileIsSeekableAndStreamAndFileWriteTheSameFile) {
  const fs::path target = folder_ / "patched.bin";
  AtomicFileWriter writer(target);
  std::fputs("size=????;", writer.file());
  writer.stream() << "payload";
  writer.stream().flush();  // before writing through file() again
  ASSERT_EQ(std::fseek(writer.file(), 5, SEEK_SET), 0);
  std::fputs("0007", writer.file());
  ASSERT_EQ(std::fseek(writer.file(), 0, SEEK_END), 0);
  EXPECT_EQ(std::ftell(writer.file()), 17);
  writer.commit();
  EXPECT_EQ(read_text(target), "size=0007;payload");
}

TEST_F(AtomicFileWriterTest, AProgramWritingByNameWritesTheTemporaryFile) {
  const fs::path target = folder_ / "figure.png";
  AtomicFileWriter writer(target);
  EXPECT_EQ(writer.temporary_path().extension(), ".png");  // tools infer the format from it
  write_text(writer.temporary_path(), "a picture");        // opened again, written in place
  writer.commit();
  EXPECT_EQ(read_text(target), "a picture");
  EXPECT_EQ(names_in(folder_), std::set<std::string>{"figure.png"});
}

TEST_F(AtomicFileWriterTest, TheFileGetsTheModeOfANewFile) {
  write_text(folder_ / "plain", "x");
  write_file_atomically(folder_ / "atomic", "x");
  EXPECT_EQ(fs::status(folder_ / "atomic").permissions(),
            fs::status(folder_ / "plain").permissions());
}

TEST_F(AtomicFileWriterTest, CommitTwiceAndStreamAfterCommitThrow) {
  AtomicFileWriter writer(folder_ / "once.txt");
  writer.commit();
  EXPECT_THROW(writer.commit(), std::runtime_error);
  EXPECT_THROW(writer.stream(), std::runtime_error);
  EXPECT_EQ(read_text(folder_ / "once.txt"), "");
}

TEST_F(AtomicFileWriterTest, WriteFileAtomicallyReplacesTheFile) {
  const fs::path target = folder_ / "config.yaml";
  write_text(target, "old: 1\n");
  write_file_atomically(target, "new: 2\n");
  EXPECT_EQ(read_text(target), "new: 2\n");
  EXPECT_EQ(names_in(folder_), std::set<std::string>{"config.yaml"});
}

// ---------------------------------------------------------------------------------------------
// Failures: one line naming the file and the reason, the old file intact
// ---------------------------------------------------------------------------------------------

TEST_F(AtomicFileWriterTest, AFileSizeLimitThrowsOneLineNamingTheFileAndKeepsTheOldFile) {
  const fs::path target = folder_ / "progress.csv";
  write_text(target, "the old text\n");
  const std::string big(64 * 1024, 'x');
  for (const bool through_stream : {true, false}) {
    SCOPED_TRACE(through_stream ? "stream()" : "file()");
    const ChildReport report =
        run_in_child([] { return limit_file_size(4096); },
                     [&] {
                       AtomicFileWriter writer(target, "table");
                       if (through_stream)
                         writer.stream() << big;
                       else
                         std::fwrite(big.data(), 1, big.size(), writer.file());
                       writer.commit();
                     });
    ASSERT_EQ(report.exit_code, 0) << "no error: " << report.message;
    EXPECT_EQ(report.message, "cannot write table '" + target.string() + "': File too large");
    EXPECT_EQ(read_text(target), "the old text\n");
    EXPECT_EQ(names_in(folder_), std::set<std::string>{"progress.csv"});
  }
}

TEST_F(AtomicFileWriterTest, AReadOnlyFolderThrowsOneLineNamingTheFileAndKeepsTheOldFile) {
  const fs::path target = folder_ / "checkpoint.ckpt";
  write_text(target, "the old checkpoint");
  fs::permissions(folder_, fs::perms::owner_read | fs::perms::owner_exec);
  const ChildReport report = run_in_child([&] { return respect_permissions(folder_); },
                                          [&] {
                                            AtomicFileWriter writer(target);
                                            writer.stream() << "the new checkpoint";
                                            writer.commit();
                                          });
  fs::permissions(folder_, fs::perms::owner_all);
  if (report.exit_code == 77) GTEST_SKIP() << "a read-only folder cannot be enforced here";
  ASSERT_EQ(report.exit_code, 0) << "no error: " << report.message;
  EXPECT_THAT(report.message, StartsWith("cannot write '" + target.string() + "': "));
  EXPECT_THAT(report.message, HasSubstr("Permission denied"));
  EXPECT_EQ(report.message.find('\n'), std::string::npos);
  EXPECT_EQ(read_text(target), "the old checkpoint");
  EXPECT_EQ(names_in(folder_), std::set<std::string>{"checkpoint.ckpt"});
}

TEST_F(AtomicFileWriterTest, AMissingFolderOrAFolderAsTargetThrowsNamingTheFile) {
  const fs::path missing = folder_ / "no" / "such" / "file.png";
  try {
    AtomicFileWriter writer(missing, "PNG");
    FAIL() << "no error for a missing folder";
  } catch (const std::runtime_error& error) {
    EXPECT_THAT(error.what(), StartsWith("cannot write PNG '" + missing.string() + "': "));
    EXPECT_THAT(error.what(), HasSubstr("No such file or directory"));
  }
  fs::create_directories(folder_ / "a_folder");
  try {
    AtomicFileWriter writer(folder_ / "a_folder");
    FAIL() << "no error for a folder";
  } catch (const std::runtime_error& error) {
    EXPECT_THAT(error.what(), HasSubstr((folder_ / "a_folder").string()));
  }
  EXPECT_THROW(AtomicFileWriter(""), std::runtime_error);
  EXPECT_EQ(names_in(folder_), std::set<std::string>{"a_folder"});
}

// ---------------------------------------------------------------------------------------------
// Temporary names
// ---------------------------------------------------------------------------------------------

TEST_F(AtomicFileWriterTest, TwoWritersOfOneTargetHaveTheirOwnTemporaryFiles) {
  const fs::path target = folder_ / "config.yaml";
  AtomicFileWriter first(target);
  AtomicFileWriter second(target);
  EXPECT_NE(first.temporary_path(), second.temporary_path());
  for (const AtomicFileWriter* writer : {&first, &second}) {
    EXPECT_EQ(writer->temporary_path().parent_path(), folder_);
    EXPECT_TRUE(AtomicFileWriter::is_temporary_name(writer->temporary_path().filename().string()))
        << writer->temporary_path();
  }
  first.stream() << "first";
  second.stream() << "second";
  first.commit();
  EXPECT_EQ(read_text(target), "first");
  second.commit();
  EXPECT_EQ(read_text(target), "second");
  EXPECT_EQ(names_in(folder_), std::set<std::string>{"config.yaml"});
}

TEST_F(AtomicFileWriterTest, AStaleTemporaryFileOfTheSameNameIsNotReused) {
  // A killed process of this pid left the name the next writer would take.
  const fs::path target = folder_ / "run.ckpt";
  const fs::path probe_name = AtomicFileWriter(target).temporary_path();  // removed again
  const std::string number =
      probe_name.stem().string().substr(probe_name.stem().string().rfind('-') + 1);
  const fs::path stale =
      AtomicFileWriter::temporary_name(target, ::getpid(), std::stoull(number) + 1);
  write_text(stale, "stale");
  AtomicFileWriter writer(target);
  EXPECT_NE(writer.temporary_path(), stale);
  writer.commit();
  EXPECT_EQ(read_text(stale), "stale");  // not this writer's to remove (a resume removes it)
}

TEST(AtomicFileWriterNameTest, TemporaryNamesAreHiddenAndKeepTheExtension) {
  EXPECT_EQ(AtomicFileWriter::temporary_name("run/checkpoint.ckpt", 4242, 7),
            fs::path("run/.checkpoint.tmp-4242-7.ckpt"));
  EXPECT_EQ(AtomicFileWriter::temporary_name("finished", 1, 0), fs::path(".finished.tmp-1-0"));
  EXPECT_EQ(AtomicFileWriter::temporary_name("videos/a.b.mp4", 12, 3),
            fs::path("videos/.a.b.tmp-12-3.mp4"));
}

TEST(AtomicFileWriterNameTest, IsTemporaryNameTellsTheSchemesNamesOnly) {
  for (const char* name : {".checkpoint.tmp-4242-7.ckpt", ".finished.tmp-1-0", ".a.b.tmp-12-3.mp4",
                           ".rl-video-episode-8.tmp-99-0.mp4"})
    EXPECT_TRUE(AtomicFileWriter::is_temporary_name(name)) << name;
  for (const char* name : {"checkpoint.ckpt", "checkpoint.tmp-1-2.ckpt", ".checkpoint.tmp-1.ckpt",
                           ".checkpoint.tmp--2.ckpt", ".checkpoint.tmp-1-x.ckpt", ".x.tmp-1-2.a.b",
                           ".tmp-1-2", "notes.tmpl", "my.tmp-video.mp4", ".my.tmp-x", "", "."})
    EXPECT_FALSE(AtomicFileWriter::is_temporary_name(name)) << name;
}

}  // namespace
}  // namespace nsr::io
