// What the program does to the file system, through the shearbench executable:
// checkpoints that refuse damage, one writer per output folder, atomic writes
// that respect devices, FIFOs and symbolic links and report every write error,
// output paths that cannot escape or be empty, no empty folders or stale
// temporaries left behind, scene units, and an interrupted run that leaves a
// checkpoint which resumes bit for bit. Every test works in a folder of its
// own (the test's name and this process's id), so concurrent runs of the
// suite do not collide.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "support/run_command.hpp"
#include <nlohmann/json.hpp>

extern char** environ;

namespace shearbench {
namespace {

namespace fs = std::filesystem;

using Outcome = test::CommandOutcome;  // output: standard error, and standard output unless redirected

const std::string kExecutable = SHEARBENCH_EXECUTABLE;

// Runs a shell command line; its output is what the command line sends to the pipe.
using test::run_shell;

// Runs `shearbench ARGUMENTS` through the shell (so ARGUMENTS may redirect) in
// folder `cwd`.
Outcome run(const std::string& arguments, const fs::path& cwd = {}) {
  std::string command = kExecutable + " " + arguments;
  if (command.find("2>&1") == std::string::npos) command += " 2>&1";
  if (!cwd.empty()) command = "cd '" + cwd.string() + "' && " + command;
  return run_shell(command);
}

std::string read_file(const fs::path& path) {
  std::ifstream file(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(file), {}};
}

void write_file(const fs::path& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// Every name in a folder, hidden ones included.
std::set<std::string> listing(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& entry : fs::recursive_directory_iterator(dir))
    names.insert(fs::relative(entry.path(), dir).string());
  return names;
}

// Temporaries of atomic writes (NAME.tmp.PID) anywhere below `dir`.
std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> found;
  for (const std::string& name : listing(dir)) {
    if (contains(name, ".tmp.")) found.push_back(name);
  }
  return found;
}

// A process id that is certainly not running: a child that has exited and been reaped.
pid_t dead_pid() {
  const pid_t child = fork();
  if (child == 0) _exit(0);
  int status = 0;
  waitpid(child, &status, 0);
  return child;
}

class FileSafety : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->test_suite_name()) + "." + info->name();
    for (char& c : name) {
      if (c == '/') c = '_';
    }
    dir_ = fs::path(::testing::TempDir()) / ("shearbench-" + name + "-" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  [[nodiscard]] const fs::path& dir() const { return dir_; }

 private:
  fs::path dir_;
};

// A short, cheap shear run; callers add --steps and the outputs.
const std::string kShear = "shear --n 108 --phi 0.5 --packing-sweeps 20 --quiet --sample-every 5 ";

std::string small_scene(const std::string& extra_run = "", const std::string& particles = "") {
  return "name = \"small\"\n[particles]\ncount = 108\nvolume_fraction = 0.5\npacking_sweeps = 20\n" + particles +
         "[contact]\nstiffness = 1\nratio = 0.3\n[flow]\nshear_rate = 0.01\n[time]\ndt = 0.02\nsteps = 40\n"
         "[run]\nkernel = \"oracle\"\nthreads = 1\n" +
         extra_run;
}

// ---- Checkpoints: a format version and a checksum --------------------------

class Checkpoint : public FileSafety {
 protected:
  // A checkpoint of 60 steps and its bytes.
  std::string make(const fs::path& file) {
    const Outcome made = run(kShear + "--steps 60 --checkpoint " + file.string());
    EXPECT_EQ(made.status, 0) << made.output;
    return read_file(file);
  }
  // Resuming `file` must be refused: status 2, the file and `why` named, nothing written.
  void expect_refused(const fs::path& file, const std::string& why, const std::string& trace) {
    const fs::path out = dir() / "out";
    const Outcome outcome = run(kShear + "--steps 120 --checkpoint " + file.string() + " --out " + out.string());
    EXPECT_EQ(outcome.status, 2) << trace << "\n" << outcome.output;
    EXPECT_TRUE(contains(outcome.output, "checkpoint " + file.string())) << trace << "\n" << outcome.output;
    EXPECT_TRUE(contains(outcome.output, why)) << trace << "\n" << outcome.output;
    EXPECT_FALSE(fs::exists(out)) << trace;
    fs::remove_all(out);
  }
};

// 64-bit FNV-1a, as the format states, written here again to check the file.
std::uint64_t fnv1a_64(const std::string& bytes) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (const char byte : bytes) {
    hash ^= static_cast<unsigned char>(byte);
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

TEST_F(Checkpoint, StartsWithItsVersionAndEndsWithTheHashOfWhatPrecedes) {
  // The published FNV-1a test vectors, so that the check below checks the format.
  ASSERT_EQ(fnv1a_64(""), 0xcbf29ce484222325ULL);
  ASSERT_EQ(fnv1a_64("a"), 0xaf63dc4c8601ec8cULL);
  ASSERT_EQ(fnv1a_64("foobar"), 0x85944171f73967e8ULL);
  const std::string bytes = make(dir() / "good.ckpt");
  ASSERT_GT(bytes.size(), 16u);
  EXPECT_EQ(bytes.substr(0, 8), "SHBCKPT3");
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + bytes.size() - 8, 8);
  EXPECT_EQ(stored, fnv1a_64(bytes.substr(0, bytes.size() - 8)));
}

TEST_F(Checkpoint, AFlippedByteAnywhereIsRefused) {
  const std::string bytes = make(dir() / "good.ckpt");
  ASSERT_GT(bytes.size(), 1000u);
  // The header, the trailer (the checksum itself) and 60 places between.
  std::vector<std::size_t> places;
  for (std::size_t k = 0; k < 8; ++k) places.push_back(k);
  for (std::size_t k = 1; k <= 60; ++k) places.push_back(8 + k * (bytes.size() - 16) / 61);
  for (std::size_t k = bytes.size() - 8; k < bytes.size(); ++k) places.push_back(k);
  const fs::path damaged = dir() / "damaged.ckpt";
  for (const std::size_t at : places) {
    std::string copy = bytes;
    copy[at] = static_cast<char>(copy[at] ^ 0x10);
    write_file(damaged, copy);
    const std::string why = at < 7 ? "is not a shearbench checkpoint" : at == 7 ? "format version" : "is damaged";
    expect_refused(damaged, why, "byte " + std::to_string(at) + " of " + std::to_string(bytes.size()));
  }
}

TEST_F(Checkpoint, ATruncatedFileIsRefused) {
  const std::string bytes = make(dir() / "good.ckpt");
  const fs::path cut = dir() / "cut.ckpt";
  for (const std::size_t size : {std::size_t{0}, std::size_t{5}, std::size_t{8}, std::size_t{12}, bytes.size() / 2,
                                 bytes.size() - 8, bytes.size() - 1}) {
    write_file(cut, bytes.substr(0, size));
    expect_refused(cut,
                   size < 7    ? "is not a shearbench checkpoint"
                   : size < 16 ? "is truncated"
                               : "is damaged or truncated",
                   "size " + std::to_string(size));
  }
  // Bytes appended are damage too.
  write_file(cut, bytes + "x");
  expect_refused(cut, "is damaged", "one byte appended");
}

TEST_F(Checkpoint, AnotherFormatVersionIsRefusedByName) {
  std::string bytes = make(dir() / "good.ckpt");
  const fs::path old = dir() / "old.ckpt";
  for (const char version : {'1', '2', '4'}) {  // 1 and 2: the formats before checksums
    bytes[7] = version;
    write_file(old, bytes);
    expect_refused(old, std::string("has format version ") + version + ", this build reads version 3 only",
                   std::string("version ") + version);
  }
}

TEST_F(Checkpoint, AnIntactFileResumesBitForBit) {
  const fs::path file = dir() / "run.ckpt";
  const Outcome first = run(kShear + "--steps 60 --checkpoint " + file.string());
  ASSERT_EQ(first.status, 0) << first.output;
  const Outcome resumed = run(kShear + "--steps 150 --json --checkpoint " + file.string());
  const Outcome straight = run(kShear + "--steps 150 --json");
  ASSERT_EQ(resumed.status, 0) << resumed.output;
  ASSERT_EQ(straight.status, 0) << straight.output;
  const auto a = nlohmann::json::parse(resumed.output), b = nlohmann::json::parse(straight.output);
  EXPECT_TRUE(a["resumed"].get<bool>());
  EXPECT_EQ(a["stress"], b["stress"]);
  EXPECT_EQ(a["velocity_profile"], b["velocity_profile"]);
  EXPECT_EQ(a["mean_contacts_per_particle"], b["mean_contacts_per_particle"]);
}

// ---- One writer per output folder ------------------------------------------

// Holds the advisory lock a run takes on `folder`, as a live run would.
class HeldLock {
 public:
  explicit HeldLock(const fs::path& folder) {
    fd_ = open((folder / ".shearbench.lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    EXPECT_GE(fd_, 0);
    EXPECT_EQ(flock(fd_, LOCK_EX | LOCK_NB), 0);
  }
  ~HeldLock() { close(fd_); }
  HeldLock(const HeldLock&) = delete;
  HeldLock& operator=(const HeldLock&) = delete;

 private:
  int fd_ = -1;
};

TEST_F(FileSafety, ASecondWriterIntoALockedFolderIsRefusedAndWritesNothing) {
  const fs::path out = dir() / "out";
  fs::create_directories(out);
  const fs::path scene = dir() / "small.toml";
  write_file(scene, small_scene());
  {
    const HeldLock lock(out);
    const std::set<std::string> before = listing(out);
    for (const std::string& arguments :
         {kShear + "--steps 40 --out " + out.string() + " --checkpoint " + (out / "checkpoint.bin").string(),
          kShear + "--steps 40 --out " + out.string(), "run " + scene.string() + " --quiet --out " + out.string()}) {
      const Outcome outcome = run(arguments);
      EXPECT_EQ(outcome.status, 2) << arguments << "\n" << outcome.output;
      EXPECT_TRUE(contains(outcome.output, "output folder " + out.string() + " is in use by another shearbench run"))
          << outcome.output;
      EXPECT_EQ(listing(out), before) << arguments;
    }
  }
  // Released: the same run goes ahead, and leaves no lock file behind.
  const Outcome outcome = run("run " + scene.string() + " --quiet --out " + out.string());
  ASSERT_EQ(outcome.status, 0) << outcome.output;
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  EXPECT_FALSE(fs::exists(out / ".shearbench.lock"));
  EXPECT_TRUE(temporaries(out).empty());
}

// ---- Atomic writes: special targets and write errors ----------------------

TEST_F(FileSafety, AFullDeviceIsReportedAndStaysADevice) {
  // A private copy of /dev/full where the system allows one, so that the
  // system's own node is never at stake.
  fs::path full = dir() / "full";
  if (mknod(full.c_str(), S_IFCHR | 0666, makedev(1, 7)) != 0) {
    if (geteuid() == 0) GTEST_SKIP() << "cannot make a device node here, and will not risk /dev/full as root";
    full = "/dev/full";
  }
  const Outcome outcome = run("curves --points 3 --out " + full.string());
  EXPECT_NE(outcome.status, 0) << outcome.output;
  EXPECT_TRUE(contains(outcome.output, "cannot write " + full.string() + ": No space left on device"))
      << outcome.output;
  struct stat status {};
  ASSERT_EQ(stat(full.c_str(), &status), 0);
  EXPECT_TRUE(S_ISCHR(status.st_mode)) << full << " was replaced";
  EXPECT_TRUE(temporaries(dir()).empty());
}

TEST_F(FileSafety, AFullStandardOutputIsReported) {
  for (const std::string& arguments : {std::string("curves --points 3"), std::string("curves"),
                                       std::string("shear --n 108 --phi 0.5 --steps 20 --packing-sweeps 20 --json")}) {
    const Outcome outcome = run(arguments + " 2>&1 >/dev/full");
    EXPECT_EQ(outcome.status, 1) << arguments << "\n" << outcome.output;
    EXPECT_TRUE(contains(outcome.output, "cannot write standard output: No space left on device")) << arguments << "\n"
                                                                                                   << outcome.output;
  }
}

TEST_F(FileSafety, ANullDeviceIsWrittenThrough) {
  fs::path null = dir() / "null";
  if (mknod(null.c_str(), S_IFCHR | 0666, makedev(1, 3)) != 0) {
    if (geteuid() == 0) GTEST_SKIP() << "cannot make a device node here, and will not risk /dev/null as root";
    null = "/dev/null";
  }
  const Outcome outcome = run("curves --points 3 --out " + null.string());
  EXPECT_EQ(outcome.status, 0) << outcome.output;
  struct stat status {};
  ASSERT_EQ(stat(null.c_str(), &status), 0);
  EXPECT_TRUE(S_ISCHR(status.st_mode)) << null << " was replaced";
}

TEST_F(FileSafety, AFifoIsWrittenThroughAndStaysAFifo) {
  const fs::path fifo = dir() / "fifo";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0666), 0);
  // Read and write ends of our own, so that neither side blocks: the writer's
  // open finds a reader, and what it writes waits in the pipe for us.
  const int fd = open(fifo.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  ASSERT_GE(fd, 0);
  const Outcome outcome = run("curves --points 3 --out " + fifo.string());
  EXPECT_EQ(outcome.status, 0) << outcome.output;
  std::string received;
  char buffer[4096];
  for (ssize_t n; (n = read(fd, buffer, sizeof buffer)) > 0;) received.append(buffer, static_cast<std::size_t>(n));
  close(fd);
  EXPECT_TRUE(contains(received, "ratio,contact_time,restitution,sticks")) << received;
  struct stat status {};
  ASSERT_EQ(lstat(fifo.c_str(), &status), 0);
  EXPECT_TRUE(S_ISFIFO(status.st_mode)) << "the FIFO was replaced";
  EXPECT_TRUE(temporaries(dir()).empty());
}

TEST_F(FileSafety, ASymbolicLinkIsFollowedAndStaysALink) {
  fs::create_directories(dir() / "data");
  fs::create_directories(dir() / "links");
  const fs::path target = dir() / "data" / "curve.csv";
  write_file(target, "old\n");
  fs::permissions(target, fs::perms::owner_read | fs::perms::owner_write);
  const fs::path link = dir() / "links" / "curve.csv";
  fs::create_symlink("../data/curve.csv", link);
  const fs::path dangling = dir() / "links" / "new.csv";
  fs::create_symlink("../data/new.csv", dangling);
  for (const fs::path& path : {link, dangling}) {
    const Outcome outcome = run("curves --points 3 --out " + path.string());
    EXPECT_EQ(outcome.status, 0) << outcome.output;
    EXPECT_TRUE(fs::is_symlink(path)) << path << " was replaced";
    EXPECT_TRUE(contains(read_file(path), "ratio,contact_time")) << path;
  }
  EXPECT_TRUE(fs::is_regular_file(dir() / "data" / "new.csv"));
  EXPECT_EQ(fs::status(target).permissions() & fs::perms::all, fs::perms::owner_read | fs::perms::owner_write);
  EXPECT_TRUE(temporaries(dir()).empty()) << temporaries(dir()).front();
}

TEST_F(FileSafety, AFolderAsAnOutputFileAndAFileAsAnOutputFolderAreRefused) {
  const Outcome outcome = run("curves --points 3 --out " + dir().string());
  EXPECT_EQ(outcome.status, 2) << outcome.output;
  EXPECT_TRUE(contains(outcome.output, "cannot write " + dir().string() + ": it is a folder")) << outcome.output;
  // and a file as an output folder.
  const fs::path file = dir() / "file";
  write_file(file, "keep");
  const Outcome shear = run(kShear + "--steps 20 --out " + file.string());
  EXPECT_EQ(shear.status, 2) << shear.output;
  EXPECT_TRUE(contains(shear.output, "output folder " + file.string() + ": " + file.string() + " is not a folder"))
      << shear.output;
  EXPECT_EQ(read_file(file), "keep");
}

// ---- Output paths -----------------------------------------------------------

TEST_F(FileSafety, AnEmptyOutputPathIsRefusedAndNothingIsWrittenHere) {
  const fs::path scene = dir() / "small.toml";
  write_file(scene, small_scene());
  const fs::path empty_output = dir() / "empty-output.toml";
  write_file(empty_output, small_scene("output = \"\"\n"));
  const fs::path cwd = dir() / "cwd";
  fs::create_directories(cwd);
  for (const auto& [arguments, expected] :
       {std::pair<std::string, std::string>{"run " + scene.string() + " --quiet --out ''", "--out = \"\" is empty"},
        {"run " + empty_output.string() + " --quiet", "run.output = \"\" is empty"},
        {"accuracy --out '' --phases 1 --ratios 0.3 --steps 0.02", "--out = \"\" is empty"},
        {"accuracy --shear --out ''", "--out = \"\" is empty"},
        {"figures --out ''", "--out = \"\" is empty"}}) {
    const Outcome outcome = run(arguments, cwd);
    EXPECT_EQ(outcome.status, 2) << arguments << "\n" << outcome.output;
    EXPECT_TRUE(contains(outcome.output, expected)) << arguments << "\n" << outcome.output;
    EXPECT_FALSE(contains(outcome.output, "wrote")) << outcome.output;
    EXPECT_TRUE(fs::is_empty(cwd)) << arguments << " wrote into the current folder";
  }
}

TEST_F(FileSafety, ASceneNameMustBeOneSafePathComponent) {
  const fs::path cwd = dir() / "cwd" / "deep";
  fs::create_directories(cwd);
  for (const std::string name : {"../../x", "a/b", "/abs", ".hidden", "..", "-dash", "sp ace", ""}) {
    std::string text = small_scene();
    text.replace(text.find("\"small\""), 7, "\"" + name + "\"");
    const fs::path scene = dir() / "named.toml";
    write_file(scene, text);
    const Outcome outcome = run("run " + scene.string() + " --quiet", cwd);
    EXPECT_EQ(outcome.status, 2) << name << "\n" << outcome.output;
    // An empty name breaks the same rule (it is not a missing key).
    EXPECT_TRUE(contains(outcome.output, "name = \"" + name +
                                             "\" is not allowed: the name is the default output folder runs/NAME, so "
                                             "it must be one path component"))
        << outcome.output;
  }
  EXPECT_EQ(listing(dir() / "cwd"), std::set<std::string>{"deep"});
  // A safe name is accepted.
  const fs::path scene = dir() / "named.toml";
  write_file(scene, small_scene());
  EXPECT_EQ(run("plan " + scene.string()).status, 0);
}

TEST_F(FileSafety, AFailedRunLeavesNoEmptyFolder) {
  // dt = 2.8 T_n at phi 0.6 blows up within a few tens of steps (exit 1).
  const std::string blowup =
      "shear --n 108 --phi 0.6 --shear-rate 0.05 --dt 2.8 --steps 20000 --sample-every 1 "
      "--packing-sweeps 50 --quiet --no-stability-check --checkpoint-every 100000 ";
  const fs::path out = dir() / "new" / "out";
  const Outcome outcome = run(blowup + "--out " + out.string() + " --checkpoint " + (dir() / "ck" / "c.bin").string());
  EXPECT_EQ(outcome.status, 1) << outcome.output;
  EXPECT_TRUE(contains(outcome.output, "went unstable")) << outcome.output;
  EXPECT_EQ(listing(dir()), std::set<std::string>{}) << "left behind";
}

TEST_F(FileSafety, StaleTemporariesOfDeadRunsAreRemovedAndLiveOnesKept) {
  const fs::path out = dir() / "out";
  fs::create_directories(out);
  const std::string dead = std::to_string(dead_pid()), live = std::to_string(getpid());
  for (const std::string& name : {"summary.json.tmp." + dead, "stress_series.csv.tmp." + dead + ".7",
                                  "summary.json.tmp." + live, std::string("summary.json.tmp.notapid")}) {
    write_file(out / name, "partial");
  }
  const Outcome outcome = run(kShear + "--steps 20 --out " + out.string());
  ASSERT_EQ(outcome.status, 0) << outcome.output;
  EXPECT_FALSE(fs::exists(out / ("summary.json.tmp." + dead)));
  EXPECT_FALSE(fs::exists(out / ("stress_series.csv.tmp." + dead + ".7")));
  EXPECT_TRUE(fs::exists(out / ("summary.json.tmp." + live))) << "a live process's temporary was removed";
  EXPECT_TRUE(fs::exists(out / "summary.json.tmp.notapid"));
}

// A write killed half way (here by the file-size limit, SIGXFSZ) leaves the old
// file whole; the next write removes the dead process's temporary.
TEST_F(FileSafety, AKilledWriteLeavesTheOldFileWholeAndItsTemporaryIsCleanedUp) {
  const fs::path target = dir() / "curve.csv";
  write_file(target, "old\n");
  const Outcome killed =
      run_shell("cd '" + dir().string() + "' && ulimit -f 1 && " + kExecutable + " curves --out curve.csv 2>&1");
  EXPECT_NE(killed.status, 0) << killed.output;
  EXPECT_EQ(read_file(target), "old\n");
  ASSERT_EQ(temporaries(dir()).size(), 1u) << "the killed write left no temporary: the test proves nothing";
  const Outcome again = run("curves --out " + target.string());
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_TRUE(contains(read_file(target), "ratio,contact_time"));
  EXPECT_TRUE(temporaries(dir()).empty()) << temporaries(dir()).front();
}

// ---- Nothing written on bad input, for every command with an output ---------

TEST_F(FileSafety, BadInputWritesNothingForEveryCommandWithAnOutput) {
  const fs::path out = dir() / "out";
  const fs::path file = dir() / "file.csv";
  const fs::path bad_scene = dir() / "bad.toml";
  write_file(bad_scene, small_scene("", "radius = -1\n"));
  const std::string o = " --out " + out.string();
  for (const auto& [arguments, expected] : std::vector<std::pair<std::string, std::string>>{
           {"accuracy --shear --kernel nope" + o, "nope"},
           {"accuracy --shear --strain 0" + o, "strain = 0"},
           {"accuracy --shear --ratio -1" + o, "ratio T_n/T_r = -1"},
           {"accuracy --ratios 0.6" + o, "ratio T_n/T_r = 0.6"},
           {"accuracy --phases 0" + o, "phases = 0"},
           {"figures --bogus" + o, "bogus"},
           {"curves --points 1 --out " + file.string(), "points = 1"},
           {"curves --min-ratio -1 --out " + file.string(), "minimum ratio = -1"},
           {"export-lammps --phi 0" + o, "phi = 0"},
           {"export-lammps --ratio -1" + o, "ratio T_n/T_r = -1"},
           {"shear --phi 0" + o + " --checkpoint " + (dir() / "ck" / "c.bin").string(), "phi = 0"},
           {"shear --kernel nope --checkpoint " + (dir() / "ck" / "c.bin").string(), "nope"},
           {"shear --checkpoint-every 0" + o, "checkpoint interval = 0"},
           {"run " + bad_scene.string() + o, "particles.radius = -1"},
           {"run " + bad_scene.string() + " --kernel nope" + o, "radius"}}) {
    const Outcome outcome = run(arguments);
    EXPECT_EQ(outcome.status, 2) << arguments << "\n" << outcome.output;
    EXPECT_TRUE(contains(outcome.output, expected)) << arguments << "\n" << outcome.output;
    const std::set<std::string> left = listing(dir());
    EXPECT_EQ(left, std::set<std::string>{"bad.toml"}) << arguments << " wrote " << *left.rbegin();
  }
}

// ---- Scene units --------------------------------------------------------------

TEST_F(FileSafety, ASceneInOtherUnitsRunsAndIsLabelledWithThem) {
  // a = 1 mm, m = 4, K = 1 (T_n = 2): the default skin is 0.3 radii, not 0.3
  // absolute, and summary.json says what a, m and T_n are.
  const fs::path scene = dir() / "mm.toml";
  std::string text = small_scene("skin = 0.5\n", "radius = 0.001\nmass = 4\n");
  text.replace(text.find("dt = 0.02"), 9, "dt = 0.04");
  write_file(scene, text);
  const fs::path out = dir() / "out";
  const Outcome outcome = run("run " + scene.string() + " --quiet --out " + out.string());
  ASSERT_EQ(outcome.status, 0) << outcome.output;
  EXPECT_TRUE(contains(outcome.output, "units      the scene's: a = 0.001, m = 4, T_n = sqrt(m/K) = 2"))
      << outcome.output;
  const auto summary = nlohmann::json::parse(read_file(out / "summary.json"));
  EXPECT_EQ(summary["units"]["radius_a"], 0.001);
  EXPECT_EQ(summary["units"]["mass_m"], 4.0);
  EXPECT_EQ(summary["units"]["spring_time_T_n"], 2.0);
  EXPECT_DOUBLE_EQ(summary["parameters"]["skin"].get<double>(), 0.5 * 0.001);
  // Without the key, the skin is 0.3 radii.
  text.replace(text.find("skin = 0.5\n"), 11, "");
  write_file(scene, text);
  fs::remove_all(out);
  ASSERT_EQ(run("run " + scene.string() + " --quiet --out " + out.string()).status, 0);
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(read_file(out / "summary.json"))["parameters"]["skin"].get<double>(),
                   0.3 * 0.001);
  // The command line's units are a = m = T_n = 1.
  const Outcome shear = run(kShear + "--steps 10 --json");
  ASSERT_EQ(shear.status, 0) << shear.output;
  const auto units = nlohmann::json::parse(shear.output)["units"];
  EXPECT_EQ(units["radius_a"], 1.0);
  EXPECT_EQ(units["spring_time_T_n"], 1.0);
}

TEST_F(FileSafety, SceneSkinIsCheckedInRadii) {
  const fs::path scene = dir() / "skin.toml";
  for (const std::string bad : {"-0.1", "4.5", "\"wide\""}) {
    write_file(scene, small_scene("skin = " + bad + "\n"));
    const Outcome outcome = run("plan " + scene.string());
    EXPECT_EQ(outcome.status, 2) << outcome.output;
    EXPECT_TRUE(contains(outcome.output, "run.skin = ")) << outcome.output;
  }
}

// ---- An interrupted run ---------------------------------------------------------

// Starts shearbench with ARGUMENTS, its standard output and error into `log`.
pid_t spawn(const std::vector<std::string>& arguments, const fs::path& log) {
  std::vector<std::string> words{SHEARBENCH_EXECUTABLE};
  words.insert(words.end(), arguments.begin(), arguments.end());
  std::vector<char*> argv;
  for (std::string& word : words) argv.push_back(word.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = -1;
  const int error = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return error == 0 ? pid : -1;
}

std::vector<std::string> words_of(const std::string& text) {
  std::vector<std::string> words;
  std::string word;
  for (const char c : text + " ") {
    if (c != ' ') {
      word += c;
    } else if (!word.empty()) {
      words.push_back(word);
      word.clear();
    }
  }
  return words;
}

TEST_F(FileSafety, SigintCheckpointsReleasesTheFolderAndResumesBitForBit) {
  const fs::path out = dir() / "out";
  const fs::path checkpoint = out / "checkpoint.bin";
  const std::string flags =
      kShear + "--checkpoint-every 200 --out " + out.string() + " --checkpoint " + checkpoint.string();
  const fs::path log = dir() / "log";
  const pid_t pid = spawn(words_of(flags + " --steps 100000000"), log);
  ASSERT_GT(pid, 0);
  // Wait for the first checkpoint: the run is then well under way.
  for (int k = 0; k < 3000 && !fs::exists(checkpoint); ++k) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(fs::exists(checkpoint)) << read_file(log);
  // While it runs, a second writer into its folder is refused (a short one, so
  // that a build without the lock, which would resume the live checkpoint,
  // fails here rather than hangs).
  const Outcome second = run(flags + " --steps 100");
  EXPECT_EQ(second.status, 2) << second.output;
  EXPECT_TRUE(contains(second.output, "is in use by another shearbench run, process " + std::to_string(pid)))
      << second.output;
  ASSERT_EQ(kill(pid, SIGINT), 0);
  int raw = 0;
  ASSERT_EQ(waitpid(pid, &raw, 0), pid);
  ASSERT_TRUE(WIFEXITED(raw)) << read_file(log);
  EXPECT_EQ(WEXITSTATUS(raw), 130) << read_file(log);
  const std::string message = read_file(log);
  const std::string said = "interrupted at step ";
  const auto at = message.find(said);
  ASSERT_NE(at, std::string::npos) << message;
  const std::uint64_t step = std::stoull(message.substr(at + said.size()));
  EXPECT_GT(step, 0u);
  // The checkpoint, and nothing else: no temporaries, no lock.
  EXPECT_EQ(listing(out), std::set<std::string>{"checkpoint.bin"});
  // It resumes, and the result is the uninterrupted run's, bit for bit.
  const std::string steps = " --steps " + std::to_string(step + 100);
  const Outcome resumed = run(flags + steps + " --json");
  const Outcome straight = run(kShear + steps + " --json");
  ASSERT_EQ(resumed.status, 0) << resumed.output;
  ASSERT_EQ(straight.status, 0) << straight.output;
  const auto a = nlohmann::json::parse(resumed.output), b = nlohmann::json::parse(straight.output);
  EXPECT_TRUE(a["resumed"].get<bool>());
  EXPECT_EQ(a["stress"], b["stress"]);
  EXPECT_EQ(a["velocity_profile"], b["velocity_profile"]);
  EXPECT_TRUE(temporaries(dir()).empty());
}

TEST_F(FileSafety, SigintWithoutACheckpointLeavesNoFolder) {
  const fs::path out = dir() / "out";
  const fs::path log = dir() / "log";
  const pid_t pid = spawn(words_of(kShear + "--steps 100000000 --out " + out.string()), log);
  ASSERT_GT(pid, 0);
  // The lock file appears once the input is checked and the run starts.
  for (int k = 0; k < 1000 && !fs::exists(out / ".shearbench.lock"); ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_EQ(kill(pid, SIGINT), 0);
  int raw = 0;
  ASSERT_EQ(waitpid(pid, &raw, 0), pid);
  ASSERT_TRUE(WIFEXITED(raw)) << "killed by the signal: " << read_file(log);
  EXPECT_EQ(WEXITSTATUS(raw), 130) << read_file(log);
  EXPECT_TRUE(contains(read_file(log), "no checkpoint was requested, so nothing was written")) << read_file(log);
  EXPECT_FALSE(fs::exists(out));
}

// A signal during the packing (SIGINT, SIGTERM, and SIGHUP, SIGQUIT, SIGUSR1
// as SIGTERM) stops it within a fraction of a second: exit 130, the lock
// released, the empty folder removed. The packing here would take minutes.
TEST_F(FileSafety, ASignalDuringThePackingStopsTheRunAtOnce) {
  for (const int signal : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGUSR1}) {
    const fs::path out = dir() / ("packing-" + std::to_string(signal));
    const fs::path log = dir() / ("packing-log-" + std::to_string(signal));
    const pid_t pid = spawn(
        words_of("shear --n 256 --phi 0.3 --packing-sweeps 2000000000 --steps 10 --quiet --out " + out.string()), log);
    ASSERT_GT(pid, 0);
    for (int k = 0; k < 1000 && !fs::exists(out / ".shearbench.lock"); ++k) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ASSERT_TRUE(fs::exists(out / ".shearbench.lock")) << read_file(log);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));  // well inside the packing
    const auto sent = std::chrono::steady_clock::now();
    ASSERT_EQ(kill(pid, signal), 0);
    int raw = 0;
    ASSERT_EQ(waitpid(pid, &raw, 0), pid);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
    ASSERT_TRUE(WIFEXITED(raw)) << "signal " << signal << " killed it: " << read_file(log);
    EXPECT_EQ(WEXITSTATUS(raw), 130) << read_file(log);
    // A liveness bound, not a speed claim: without the check the packing runs on for minutes.
    EXPECT_LT(seconds, 10.0) << "signal " << signal;
    EXPECT_TRUE(contains(read_file(log), "stopped during the packing, at sweep ")) << read_file(log);
    EXPECT_FALSE(fs::exists(out)) << "signal " << signal;
  }
}

}  // namespace
}  // namespace shearbench
