#include "qemu_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "nanoservo/closed_loop/wire_format.hpp"
#include "virtual_stage.hpp"

namespace nanoservo::qemu_board {
namespace {

std::vector<std::string> qemu_arguments(const LaunchSpec& spec, const std::string& stage) {
  std::string append;
  for (const std::string& flag : spec.flags) append += flag + " ";
  append += stage;
  std::vector<std::string> args = {spec.qemu,
                                   "-M",
                                   spec.machine,
                                   "-display",
                                   "none",
                                   "-monitor",
                                   "none",
                                   "-icount",
                                   kIcount,
                                   "-serial",
                                   "pty",
                                   "-semihosting-config",
                                   "enable=on,target=native",
                                   "-kernel",
                                   spec.image.string(),
                                   "-append",
                                   append};
  args.insert(args.end(), spec.extra.begin(), spec.extra.end());
  return args;
}

int spawn(const std::vector<std::string>& args, const std::filesystem::path& log) {
  const int pid = fork();
  if (pid != 0) return pid;
  const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
  }
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  execvp(argv[0], argv.data());
  _exit(127);
}

}  // namespace

std::string numeric_of(const std::string& machine) {
  return machine == "mps2-an385" ? "q31" : "f32";
}

std::filesystem::path write_stage_file(const std::filesystem::path& work,
                                       const std::string& numeric) {
  sim::VirtualStageOptions options;
  options.numeric = numeric;
  const sim::VirtualStage stage = sim::describe_virtual_stage(options);
  std::vector<std::byte> encoded(closed_loop::kMaxEncodedBytes);
  encoded.resize(closed_loop::encode(stage.loop.input, encoded));
  if (encoded.empty()) throw std::runtime_error("the stage does not fit the image's buffer");
  std::filesystem::create_directories(work);
  const std::filesystem::path file = work / ("stage-" + numeric + ".pil");
  std::ofstream out(file, std::ios::binary);
  out.write(reinterpret_cast<const char*>(encoded.data()),
            static_cast<std::streamsize>(encoded.size()));
  if (!out) throw std::runtime_error("cannot write " + file.string());
  return file;
}

QemuProcess::QemuProcess(const LaunchSpec& spec) : log_path_(spec.work / "qemu.log") {
  const std::filesystem::path stage = write_stage_file(spec.work, numeric_of(spec.machine));
  std::filesystem::remove(log_path_);  // a previous run's announcement is not this one's
  pid_ = spawn(qemu_arguments(spec, stage.string()), log_path_);
  const std::regex announced("char device redirected to (/dev/pts/[0-9]+)");
  for (int i = 0; i < 200 && pty_.empty(); ++i) {
    std::smatch match;
    const std::string text = log();
    if (std::regex_search(text, match, announced)) pty_ = match[1];
    if (pty_.empty()) {
      if (!running()) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  if (pty_.empty()) {
    const std::string output = log();
    stop();
    throw std::runtime_error("QEMU announced no pty within 10 s; its output:\n" + output);
  }
}

QemuProcess::~QemuProcess() {
  stop();
}

bool QemuProcess::running() {
  if (pid_ <= 0) return false;
  int status = 0;
  if (waitpid(pid_, &status, WNOHANG) == pid_) {
    pid_ = -1;
    return false;
  }
  return true;
}

void QemuProcess::stop() {
  if (!running()) return;
  kill(pid_, SIGTERM);
  for (int i = 0; i < 40 && running(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (running()) {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }
}

std::string QemuProcess::log() const {
  std::ifstream in(log_path_);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace nanoservo::qemu_board
