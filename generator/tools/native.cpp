#include "tools/native.hpp"

#include "tools/controller_dir.hpp"

#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/text.hpp"
#include "family/family_emit.hpp"
#include "emit/embedded_files.hpp"
#include "emit/emit.hpp"
#include "emit/render.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>

namespace empcc {

namespace fs = std::filesystem;

// The sandboxed child (templates/host_runner.c) and its socket; one request at a time.
class ControllerProcess {
  public:
    ControllerProcess(const fs::path& program, std::string what) : what_(std::move(what)) {
        int sv[2];
        if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0)
            throw InputError(what_ + ": cannot create a socket for the controller (" + std::strerror(errno) + ")");
        posix_spawn_file_actions_t fa;
        posix_spawn_file_actions_init(&fa);
        posix_spawn_file_actions_adddup2(&fa, sv[1], 0);  // dup2 clears CLOEXEC on fd 0
        posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
        const std::string path = program.string();
        char* argv[] = {const_cast<char*>(path.c_str()), nullptr};
        // No environment: nothing of the user's reaches the controller's process, except for
        // instrumenting it (bench/callgrind_online_vs_explicit.sh): EMPCC_SANDBOX=off keeps
        // the environment valgrind needs and leaves seccomp off; the object checks still apply.
        char* no_env[] = {nullptr};
        const char* sandbox = std::getenv("EMPCC_SANDBOX");
        char** envp = sandbox && std::string(sandbox) == "off" ? environ : no_env;
        const int rc = posix_spawn(&pid_, path.c_str(), &fa, nullptr, argv, envp);
        posix_spawn_file_actions_destroy(&fa);
        ::close(sv[1]);
        if (rc != 0) {
            ::close(sv[0]);
            throw InputError(what_ + ": cannot start the controller's process (" + std::strerror(rc) + ")");
        }
        fd_ = sv[0];
    }
    // The child exits at the end of its socket; one that has not within 2 s is killed.
    ~ControllerProcess() {
        ::close(fd_);
        if (pid_ < 0) return;
        int status = 0;
        for (int i = 0; i < 200; ++i) {
            if (::waitpid(pid_, &status, WNOHANG) == pid_) return;
            ::usleep(10000);
        }
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, &status, 0);
    }
    ControllerProcess(const ControllerProcess&) = delete;
    ControllerProcess& operator=(const ControllerProcess&) = delete;

    // Sends op with n and payload (and `extra` after the header for 'T'), reads `reply` doubles,
    // all within timeout_s (a child that stops reading or answering is stopped).
    std::vector<double> call(char op, std::uint32_t n, const std::vector<double>& payload, std::size_t reply,
                             const std::uint32_t* extra = nullptr, double timeout_s = 30) {
        const std::lock_guard<std::mutex> lock(mutex_);
        const auto deadline =
            std::chrono::steady_clock::now() +
            std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(timeout_s));
        const std::uint32_t head[2] = {static_cast<std::uint32_t>(op), n};
        transfer(const_cast<std::uint32_t*>(head), sizeof head, deadline, timeout_s, true);
        if (extra) transfer(const_cast<std::uint32_t*>(extra), sizeof *extra, deadline, timeout_s, true);
        transfer(const_cast<double*>(payload.data()), payload.size() * sizeof(double), deadline, timeout_s, true);
        std::vector<double> out(reply);
        transfer(out.data(), reply * sizeof(double), deadline, timeout_s, false);
        return out;
    }

  private:
    // n bytes sent from or received into p before the deadline.
    void transfer(void* p, std::size_t n, std::chrono::steady_clock::time_point deadline, double timeout_s,
                  bool sending) {
        char* c = static_cast<char*>(p);
        while (n > 0) {
            const auto left =
                std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
            pollfd pf{fd_, static_cast<short>(sending ? POLLOUT : POLLIN), 0};
            const int r = left.count() > 0 ? ::poll(&pf, 1, static_cast<int>(left.count())) : 0;
            if (r < 0 && errno == EINTR) continue;
            if (r == 0) {
                char t[64];
                std::snprintf(t, sizeof t, "it did not answer within %g s", timeout_s);
                stopped(t);
            }
            const ssize_t k =
                sending ? ::send(fd_, c, n, MSG_NOSIGNAL | MSG_DONTWAIT) : ::recv(fd_, c, n, MSG_DONTWAIT);
            if (k < 0 && (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK)) continue;
            if (k <= 0) stopped("");
            c += k;
            n -= static_cast<std::size_t>(k);
        }
    }
    // The child is gone or stuck: killed, its end reported (a seccomp kill is SIGSYS).
    [[noreturn]] void stopped(std::string why) {
        ::kill(pid_, SIGKILL);
        int status = 0;
        const bool reaped = ::waitpid(pid_, &status, 0) == pid_;
        pid_ = -1;  // reaped: its number may be another process's from now on
        if (why.empty() && reaped) {
            if (WIFSIGNALED(status) && WTERMSIG(status) == SIGSYS)
                why =
                    "it made a system call that the sandbox forbids (a controller computes, it does not call the "
                    "system)";
            else if (WIFSIGNALED(status))
                why = std::string("it was stopped by signal ") + strsignal(WTERMSIG(status));
            else
                why = "it exited with status " + std::to_string(WEXITSTATUS(status)) +
                      (WEXITSTATUS(status) == 3 ? " (the sandbox could not be set up)" : "");
        }
        throw InputError(what_ + ": the controller's process stopped: " + why);
    }

    std::string what_;
    pid_t pid_ = -1;
    int fd_ = -1;
    std::mutex mutex_;
};

namespace {

// Largest controller file read (the tables of a several-MB partition are tens of MB of C).
constexpr std::uintmax_t max_controller_file = 256u << 20;
// Longest compile of a controller (tens of MB of tables take a minute or two at -O2).
constexpr int compile_seconds = 900;
// Doubles per request, as templates/host_runner.c's buffers hold them.
constexpr std::size_t runner_doubles = 65536;

std::string shell_quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

// The controller in dir: the prefix of its only <prefix>_mpc_config.h, or of a family's, whose
// members' are <prefix>_l<k>_mpc_config.h; a valid prefix.
struct DirPrefix {
    std::string prefix;
    bool family = false;
};

// name is <prefix>_l<digits>.
bool member_name(const std::string& name, const std::string& prefix) {
    return name.size() > prefix.size() + 2 && name.compare(0, prefix.size() + 2, prefix + "_l") == 0 &&
           name.find_first_not_of("0123456789", prefix.size() + 2) == std::string::npos;
}

DirPrefix controller_prefix(const fs::path& dir) {
    const std::string suffix = "_mpc_config.h";
    std::vector<std::string> found;
    std::error_code ec;
    for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
        const std::string name = e.path().filename().string();
        if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
            found.push_back(name.substr(0, name.size() - suffix.size()));
    }
    if (ec) throw InputError(dir.string() + ": cannot read the controller directory (" + ec.message() + ")");
    std::sort(found.begin(), found.end(), [](const std::string& a, const std::string& b) {
        return a.size() != b.size() ? a.size() < b.size() : a < b;
    });
    const bool family = found.size() > 1 && std::all_of(found.begin() + 1, found.end(),
                                                        [&](const std::string& m) { return member_name(m, found[0]); });
    if (found.empty() || (found.size() > 1 && !family))
        throw InputError(dir.string() + ": expected one generated controller (<prefix>_mpc_config.h) or one family " +
                         "(<prefix>_mpc_config.h and its members' <prefix>_l<k>_mpc_config.h), found " +
                         std::to_string(found.size()) + " config headers");
    try {
        check_prefix(found[0]);
    } catch (const std::exception& e) {
        throw InputError(dir.string() + ": " + found[0] + suffix + ": not a controller's name (" + e.what() + ")");
    }
    return {found[0], family};
}

// A regular file's bytes (not through a symlink, not a device or FIFO: opened once and checked
// on its descriptor), at most max_controller_file.
std::string read_regular(const fs::path& path, const std::string& what) {
    const std::string name = path.filename().string();
    const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
    struct stat st {};
    if (fd < 0 || ::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        if (fd >= 0) ::close(fd);
        throw InputError(what + ": " + name + " is not a regular file one can read");
    }
    std::string bytes;
    char buf[65536];
    for (ssize_t k; (k = ::read(fd, buf, sizeof buf)) != 0;) {
        if (k < 0 && errno == EINTR) continue;
        if (k < 0 || bytes.size() + static_cast<std::size_t>(k) > max_controller_file) {
            ::close(fd);
            throw InputError(what + ": " + name + (k < 0 ? ": cannot be read" : " is larger than 256 MB"));
        }
        bytes.append(buf, static_cast<std::size_t>(k));
    }
    ::close(fd);
    return bytes;
}

// The manifest's (name -> hash) entries.
std::map<std::string, std::string> read_manifest(const fs::path& dir) {
    const std::string what = dir.string();
    if (!fs::exists(dir / controller_manifest))
        throw InputError(what + ": no " + controller_manifest +
                         ": not a complete controller (a generate that did not "
                         "finish?); generate it again");
    return parse_manifest(read_regular(dir / controller_manifest, what), what);
}

// A file the manifest lists, read once and checked against its hash.
std::string listed_file(const fs::path& dir, const std::map<std::string, std::string>& hashes,
                        const std::string& name) {
    const std::string what = dir.string();
    const auto hash = hashes.find(name);
    if (hash == hashes.end())
        throw InputError(what + ": " + controller_manifest + " does not list " + name +
                         " (every file of the controller must be listed); generate it again");
    if (!fs::exists(dir / name)) throw InputError(what + ": " + name + " (in " + controller_manifest + ") is missing");
    std::string bytes = read_regular(dir / name, what);
    if (text_hash(bytes) != hash->second)
        throw InputError(what + ": " + name + " differs from " + controller_manifest +
                         " (files of two generations, or edited); generate it again");
    return bytes;
}

// The files, which the manifest must list exactly, each once, read and checked.
std::map<std::string, std::string> checked_files(const fs::path& dir, const std::map<std::string, std::string>& hashes,
                                                 const std::vector<std::string>& expected, const std::string& prefix) {
    for (const std::string& name : expected)
        if (!hashes.count(name))
            throw InputError(dir.string() + ": " + controller_manifest + " does not list " + name +
                             " (every file of the controller must be listed); generate it again");
    for (const auto& entry : hashes)
        if (std::find(expected.begin(), expected.end(), entry.first) == expected.end())
            throw InputError(dir.string() + ": " + controller_manifest + " lists " + shown_text(entry.first) +
                             ", not a file of the controller " + prefix);
    std::map<std::string, std::string> files;
    for (const auto& entry : hashes) files.emplace(entry.first, listed_file(dir, hashes, entry.first));
    return files;
}

// What a controller's config header states of its generation, checked against its manifest:
// the input hash, the reduced formulation its tables solve (its file and hash), the number type.
struct ConfigFacts {
    std::string input_hash, formulation_file, formulation_hash, real, tables;
    std::size_t max_operations = 0, choice_budget = 0;
};

ConfigFacts config_facts(const fs::path& dir, const std::map<std::string, std::string>& files, const std::string& p) {
    const std::string what = dir.string(), config_name = p + "_mpc_config.h";
    const std::string& config = files.at(config_name);
    const std::string guard = prefix_guard(p);
    ConfigFacts c;
    c.input_hash = define_string(config, guard + "_MPC_INPUT_HASH");
    if (c.input_hash.empty())
        throw InputError(what + ": " + config_name + " states no input hash (not generated by this empcc?)");
    // The hashes are checked for their form here, so that no message quotes a hostile value.
    if (!is_text_hash(c.input_hash))
        throw InputError(what + ": " + config_name + " states an input hash that is not 16 hex digits");
    // The formulation the tables solve: the header's statement and the manifest must agree.
    const std::string stated = define_string(config, guard + "_MPC_FORMULATION_HASH");
    if (!stated.empty() && !is_text_hash(stated))
        throw InputError(what + ": " + config_name + " states a formulation hash that is not 16 hex digits");
    if (const auto f = files.find(p + "_formulation.json"); f != files.end()) {
        c.formulation_file = (dir / f->first).string();
        c.formulation_hash = text_hash(f->second);
    }
    if (stated != c.formulation_hash)
        throw InputError(
            what + ": " + config_name + " states the formulation hash '" + stated + "', the manifest " +
            (c.formulation_hash.empty() ? "lists no " + p + "_formulation.json" : "lists " + c.formulation_hash));
    const std::string stated_file = define_string(config, guard + "_MPC_FORMULATION_FILE");
    if (stated_file != (c.formulation_hash.empty() ? "" : p + "_formulation.json"))
        throw InputError(what + ": " + config_name + " states the formulation file '" + shown_text(stated_file) +
                         "', the manifest " +
                         (c.formulation_hash.empty() ? "lists none" : "lists " + p + "_formulation.json"));
    c.real = define_string(config, guard + "_MPC_REAL");
    // generate's options as stated, for the regeneration (checked here: the value reaches messages)
    c.tables = define_string(config, guard + "_MPC_TABLES_OPTION");
    if (c.tables != "tree" && c.tables != "lattice" && c.tables != "auto")
        throw InputError(what + ": " + config_name + " states the tables option '" + shown_text(c.tables) +
                         "' (tree, lattice or auto)");
    const auto count = [&](const char* macro, const char* name) {
        const std::string n = define_value(config, guard + macro);
        if (n.empty() || n.size() > 12 || n.find_first_not_of("0123456789") != std::string::npos)
            throw InputError(what + ": " + config_name + " states the " + name + " '" + shown_text(n) +
                             "' (a number of at most 12 digits)");
        return static_cast<std::size_t>(std::stoull(n));
    };
    c.max_operations = count("_MPC_MAX_OPERATIONS", "operation limit");
    c.choice_budget = count("_MPC_CHOICE_BUDGET", "flash budget of the tables' choice");
    return c;
}

// Runs a shell command with no input and a time limit (hostile source can make a compiler
// wait, e.g. on an #include of a device), returns its exit status and merged output, control
// characters but newline and tab shown as '?' (a hostile file's bytes reach the messages).
int run(const std::string& command, std::string& output) {
    FILE* p =
        popen(("timeout -k 10 " + std::to_string(compile_seconds) + " " + command + " < /dev/null 2>&1").c_str(), "r");
    if (!p) return -1;
    char buf[4096];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) output.append(buf, n);
    for (char& ch : output)
        if (std::iscntrl(static_cast<unsigned char>(ch)) && ch != '\n' && ch != '\t') ch = '?';
    if (output.size() > 20000) output = output.substr(0, 20000) + "\n[...]";
    return pclose(p);
}

struct WorkDir {
    fs::path path;
    ~WorkDir() {
        std::error_code ec;
        if (!path.empty()) fs::remove_all(path, ec);
    }
};

void write_text(const fs::path& path, const std::string& text) {
    std::ofstream f(path, std::ios::binary);
    f << text;
    if (!f) throw InputError("cannot write " + path.string());
}

// A source file in the work directory and the symbols its object may have.
struct Unit {
    std::string source;
    ObjectSymbols symbols;
};

// Writes the adapter (host_shim.c, the first unit) and the runner into work (the controller's
// files already copied there), compiles each unit and checks its object, links them with the
// runner; the program's path.
fs::path build_runner(const WorkDir& work, const std::string& shim, const std::vector<Unit>& units,
                      const std::string& what) {
    const fs::path runner = work.path / "host_runner.c", program = work.path / "controller";
    write_text(work.path / "host_shim.c", shim);
    write_text(runner, embedded_file("templates/host_runner.c"));
    const char* cc_env = std::getenv("CC");
    const std::string cc = cc_env && *cc_env ? cc_env : "cc";
    const auto run_or_throw = [&what](const std::string& cmd) {
        std::string output;
        if (run(cmd, output) != 0)
            throw InputError(what + ": compiling the controller failed (" + cmd + "):\n" + output);
    };
    std::string objects;
    for (std::size_t k = 0; k < units.size(); ++k) {
        const fs::path obj = work.path / ("unit" + std::to_string(k) + ".o");
        run_or_throw(cc + " -std=c99 -O2 -ffp-contract=off -fno-stack-protector -fno-lto -fPIE -I " +
                     shell_quote(work.path.string()) + " -c " + shell_quote((work.path / units[k].source).string()) +
                     " -o " + shell_quote(obj.string()));
        const std::string problem = object_problem(read_regular(obj, what), units[k].symbols);
        if (!problem.empty())
            throw InputError(what + ": refused: the compiled controller has " + problem +
                             "; a generated controller has none, so this one was changed");
        objects += " " + shell_quote(obj.string());
    }
    run_or_throw(cc + " -O2 -fno-lto -fPIE -pie " + shell_quote(runner.string()) + objects + " -o " +
                 shell_quote(program.string()));
    return program;
}

// A private directory for compiling, with the named files copied into it.
void make_work(WorkDir& work, const std::map<std::string, std::string>& files, const std::vector<std::string>& names,
               const std::string& what) {
    std::string tmpl = (fs::temp_directory_path() / "empcc-native-XXXXXX").string();
    if (!mkdtemp(tmpl.data())) throw InputError("cannot create a temporary directory for compiling " + what);
    work.path = tmpl;
    for (const std::string& name : names) write_text(work.path / name, files.at(name));
}

std::vector<double> flatten(const std::vector<Eigen::VectorXd>& thetas, std::size_t from, std::size_t n, int d) {
    std::vector<double> out;
    out.reserve(n * static_cast<std::size_t>(d));
    for (std::size_t i = from; i < from + n; ++i) out.insert(out.end(), thetas[i].data(), thetas[i].data() + d);
    return out;
}

}  // namespace

std::vector<std::string> controller_files(const std::string& prefix, bool formulation) {
    std::vector<std::string> f = {prefix + "_mpc.h", prefix + "_mpc_config.h", prefix + "_mpc.c",
                                  "empcc_pwa.h",     "example_main.c",         "CMakeLists.txt"};
    if (formulation) f.push_back(prefix + "_formulation.json");
    return f;
}

std::vector<std::string> family_files(const std::string& prefix, const std::vector<std::string>& members,
                                      const std::vector<std::string>& with_formulation) {
    std::vector<std::string> f = controller_files(prefix, false);
    for (const std::string& m : members) {
        for (const char* suffix : {"_mpc.h", "_mpc_config.h", "_mpc.c"}) f.push_back(m + suffix);
        if (std::find(with_formulation.begin(), with_formulation.end(), m) != with_formulation.end())
            f.push_back(m + "_formulation.json");
    }
    return f;
}

NativeController NativeController::load(const std::string& dir_text) {
    const fs::path dir = fs::absolute(dir_text);
    const DirPrefix found = controller_prefix(dir);
    return found.family ? load_family(dir.string(), found.prefix) : load_single(dir.string(), found.prefix);
}

NativeController NativeController::load_single(const std::string& dir, const std::string& p) {
    NativeController c;
    c.prefix_ = p;
    const std::map<std::string, std::string> hashes = read_manifest(dir);
    c.files_ = checked_files(dir, hashes, controller_files(p, hashes.count(p + "_formulation.json") > 0), p);
    const ConfigFacts facts = config_facts(dir, c.files_, p);
    c.input_hash_ = facts.input_hash;
    c.formulation_file_ = facts.formulation_file;
    c.formulation_hash_ = facts.formulation_hash;
    c.tables_ = facts.tables;
    c.max_operations_ = facts.max_operations;
    c.choice_budget_ = facts.choice_budget;
    WorkDir work;
    make_work(work, c.files_, {p + "_mpc.c", p + "_mpc.h", p + "_mpc_config.h", "empcc_pwa.h"}, dir);
    const std::string shim = render_template("templates/host_shim.c.in", {{"PREFIX", p}, {"GUARD", prefix_guard(p)}});
    c.start(build_runner(work, shim, {{"host_shim.c", controller_symbols(p)}}, dir).string(), dir, facts.real);
    return c;
}

namespace {

// The family config, read and checked before the rest of the directory: it names the files.
FamilyConfig family_config(const fs::path& dir, const std::map<std::string, std::string>& hashes,
                           const std::string& p) {
    const std::string config = listed_file(dir, hashes, p + "_mpc_config.h");
    if (!is_family_config(config, p))
        throw InputError(dir.string() + ": " + p + "_mpc_config.h is not a controller family's, but " + p +
                         "_l<k>_mpc_config.h files lie beside it");
    return parse_family_config(config, p, max_family_members, dir.string());
}

// The family adapter: templates/host_family_shim.c.in with the members' boxes.
std::string family_shim(const std::string& p, const std::vector<std::string>& members) {
    std::string lo, hi;
    for (const std::string& m : members) {
        lo += (lo.empty() ? "    {" : ",\n    {") + prefix_guard(m) + "_MPC_BOX_LO_LIST}";
        hi += (hi.empty() ? "    {" : ",\n    {") + prefix_guard(m) + "_MPC_BOX_HI_LIST}";
    }
    return render_template("templates/host_family_shim.c.in",
                           {{"PREFIX", p}, {"GUARD", prefix_guard(p)}, {"MEMBER_BOX_LO", lo}, {"MEMBER_BOX_HI", hi}});
}

}  // namespace

NativeController NativeController::load_family(const std::string& dir, const std::string& p) {
    NativeController c;
    c.prefix_ = p;
    const std::map<std::string, std::string> hashes = read_manifest(dir);
    const FamilyConfig fc = family_config(dir, hashes, p);
    std::vector<std::string> with_formulation;
    for (const std::string& m : fc.members)
        if (hashes.count(m + "_formulation.json")) with_formulation.push_back(m);
    c.files_ = checked_files(dir, hashes, family_files(p, fc.members, with_formulation), p);
    const std::string& config = c.files_.at(p + "_mpc_config.h");
    c.input_hash_ = define_string(config, prefix_guard(p) + "_MPC_INPUT_HASH");
    if (!is_text_hash(c.input_hash_))
        throw InputError(dir + ": " + p + "_mpc_config.h states no input hash of 16 hex digits");
    const std::string real = define_string(config, prefix_guard(p) + "_MPC_REAL");
    std::vector<std::string> sources = {p + "_mpc.c", p + "_mpc.h", p + "_mpc_config.h", "empcc_pwa.h"};
    std::vector<Unit> units = {{"host_shim.c", family_symbols(p, fc.members)}};
    for (std::size_t k = 0; k < fc.members.size(); ++k) {
        const std::string& m = fc.members[k];
        const ConfigFacts facts = config_facts(dir, c.files_, m);
        if (facts.input_hash != c.input_hash_ || facts.real != real)
            throw InputError(dir + ": " + m + "_mpc_config.h states the input hash " + facts.input_hash +
                             " and number type '" + shown_text(facts.real) + "', the family " + c.input_hash_ +
                             " and '" + shown_text(real) + "'");
        const auto stored = [&real](double x) {
            return real == "float" ? static_cast<double>(static_cast<float>(x)) : x;
        };
        const std::string& member_config = c.files_.at(m + "_mpc_config.h");
        const auto box = [&](const char* list) {
            std::vector<double> v = define_list(member_config, prefix_guard(m) + list, dir);
            for (double& x : v) x = stored(x);
            return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())).eval();
        };
        c.members_.push_back({m, stored(fc.ropes[k]), stored(fc.alphas[k]), facts.formulation_file,
                              facts.formulation_hash, box("_MPC_BOX_LO_LIST"), box("_MPC_BOX_HI_LIST")});
        for (const char* suffix : {"_mpc.c", "_mpc.h", "_mpc_config.h"}) sources.push_back(m + suffix);
        units.push_back({m + "_mpc.c", member_symbols(m)});
    }
    c.scheduling_ = fc.scheduling;
    WorkDir work;
    make_work(work, c.files_, sources, dir);
    c.start(build_runner(work, family_shim(p, fc.members), units, dir).string(), dir, real);
    if (c.n_theta_ != 5) throw InputError(dir + ": the family states " + std::to_string(c.n_theta_) + " parameters");
    for (const LoadedMember& m : c.members_)
        if (m.box_lo.size() != 4 || m.box_hi.size() != 4)
            throw InputError(dir + ": " + m.prefix + "_mpc_config.h states no box of 4 parameters");
    return c;
}

std::string wasm_controller(const NativeController& c, const std::string& what) {
    const std::string& p = c.prefix();
    std::vector<std::string> names, members;
    for (const auto& [name, text] : c.files()) names.push_back(name);
    for (const LoadedMember& m : c.members()) members.push_back(m.prefix);
    WorkDir work;
    make_work(work, c.files(), names, what);
    const std::map<std::string, std::string> subst = {{"PREFIX", p}, {"GUARD", prefix_guard(p)}};
    write_text(work.path / "host_shim.c",
               c.family() ? family_shim(p, members) : render_template("templates/host_shim.c.in", subst));
    write_text(work.path / "console_shim.c", render_template("templates/console_shim.c.in", subst));
    const char* cc_env = std::getenv("EMPCC_WASM_CC");
    const std::string cc = cc_env && *cc_env ? cc_env : "clang";
    const fs::path module = work.path / "controller.wasm";
    std::string sources = shell_quote((work.path / "console_shim.c").string());
    for (const std::string& m : members) sources += " " + shell_quote((work.path / (m + "_mpc.c")).string());
    const std::string cmd = cc +
                            " --target=wasm32 -std=c99 -O2 -ffp-contract=off -ffreestanding -nostdlib -Wl,--no-entry "
                            "-Wl,--export=console_io -Wl,--export=console_eval -Wl,--export=console_alpha "
                            "-Wl,--strip-all -I " +
                            shell_quote(work.path.string()) + " " + sources + " -o " + shell_quote(module.string());
    std::string output;
    if (run(cmd, output) != 0)
        throw InputError(what + ": compiling the controller to WebAssembly failed (" + cmd + "):\n" + output);
    std::string bytes = read_regular(module, what);
    const std::string problem = wasm_problem(bytes, {"memory", "console_io", "console_eval", "console_alpha"});
    if (!problem.empty())
        throw InputError(what + ": refused: the controller's WebAssembly module has " + problem +
                         "; a generated controller's has none, so this one was changed");
    return bytes;
}

void NativeController::start(const std::string& program, const std::string& what, const std::string& stated_real) {
    process_ = std::make_shared<ControllerProcess>(program, what);
    const std::vector<double> head = process_->call('I', 0, {}, 1);
    if (!(head[0] >= 1 && head[0] <= 1024) || head[0] != std::floor(head[0]))
        throw InputError(what + ": the controller states " + std::to_string(head[0]) + " parameters");
    n_theta_ = static_cast<int>(head[0]);
    const std::vector<double> info = process_->call('I', 1, {}, 7 + 2 * static_cast<std::size_t>(n_theta_));
    static const char* const reals[] = {"float", "double", "q31"};
    if (!(info[1] == 0 || info[1] == 1 || info[1] == 2))
        throw InputError(what + ": the controller states no number type");
    real_ = reals[static_cast<int>(info[1])];
    if (stated_real != real_)
        throw InputError(what + ": " + prefix_ + "_mpc_config.h states the number type '" + shown_text(stated_real) +
                         "', its tables are " + real_);
    ts_ = info[2];
    alpha_ = info[3];
    u_min_ = info[4];
    u_max_ = info[5];
    u_safe_ = info[6];
    box_lo_ = Eigen::Map<const Eigen::VectorXd>(info.data() + 7, n_theta_);
    box_hi_ = Eigen::Map<const Eigen::VectorXd>(info.data() + 7 + n_theta_, n_theta_);
}

std::vector<double> NativeController::alpha_at(const std::vector<double>& rope_lengths) const {
    std::vector<double> out;
    for (std::size_t i = 0; i < rope_lengths.size(); i += runner_doubles) {
        const std::size_t n = std::min(runner_doubles, rope_lengths.size() - i);
        const std::vector<double> part(rope_lengths.begin() + static_cast<std::ptrdiff_t>(i),
                                       rope_lengths.begin() + static_cast<std::ptrdiff_t>(i + n));
        const std::vector<double> r = process_->call('A', static_cast<std::uint32_t>(n), part, n);
        out.insert(out.end(), r.begin(), r.end());
    }
    return out;
}

namespace {
void check_size(const NativeController& c, const Eigen::VectorXd& theta) {
    if (theta.size() != c.n_theta())
        throw InputError("controller " + c.prefix() + ": theta has " + std::to_string(theta.size()) +
                         " entries, expected " + std::to_string(c.n_theta()));
}
}  // namespace

NativeController NativeController::member(std::size_t k) const {
    if (k >= members_.size()) throw std::logic_error("NativeController::member: no member " + std::to_string(k));
    const LoadedMember& m = members_[k];
    NativeController v = *this;
    v.members_.clear();
    v.scheduling_.clear();
    v.prefix_ = m.prefix;
    v.formulation_file_ = m.formulation_file;
    v.formulation_hash_ = m.formulation_hash;
    v.n_theta_ = n_theta_ - 1;
    v.box_lo_ = m.box_lo;
    v.box_hi_ = m.box_hi;
    v.files_.clear();
    for (const std::string& name : {m.prefix + "_mpc.h", m.prefix + "_mpc_config.h", m.prefix + "_mpc.c",
                                    m.prefix + "_formulation.json", std::string("empcc_pwa.h")})
        if (const auto f = files_.find(name); f != files_.end()) v.files_.insert(*f);
    return v.at_rope(m.l);
}

NativeController NativeController::at_rope(double l) const {
    if (family()) throw std::logic_error("NativeController::at_rope: a family's member(k) first");
    NativeController v = *this;
    v.rope_ = l;
    v.alpha_ = alpha_at(l);
    return v;
}

std::vector<Eigen::VectorXd> NativeController::sent(const std::vector<Eigen::VectorXd>& thetas) const {
    for (const Eigen::VectorXd& t : thetas) check_size(*this, t);
    if (!rope_) return thetas;
    std::vector<Eigen::VectorXd> out;
    out.reserve(thetas.size());
    for (const Eigen::VectorXd& t : thetas) {
        out.emplace_back(t.size() + 1);
        out.back() << t, *rope_;
    }
    return out;
}

std::vector<std::pair<int, double>> NativeController::eval_many(const std::vector<Eigen::VectorXd>& given) const {
    const std::vector<Eigen::VectorXd> thetas = sent(given);
    const int d = n_theta_ + (rope_ ? 1 : 0);
    std::vector<std::pair<int, double>> out;
    out.reserve(thetas.size());
    const std::size_t batch = runner_doubles / static_cast<std::size_t>(std::max(2, d));
    for (std::size_t i = 0; i < thetas.size(); i += batch) {
        const std::size_t n = std::min(batch, thetas.size() - i);
        const std::vector<double> r =
            process_->call('E', static_cast<std::uint32_t>(n), flatten(thetas, i, n, d), 2 * n);
        for (std::size_t k = 0; k < n; ++k) {
            const double s = r[2 * k];
            // Status bits as the runtime defines them; anything else is reported as a bad table.
            const int status =
                s >= 0 && s < 256 && s == std::floor(s) ? static_cast<int>(s) : ControllerStatus::bad_table;
            out.emplace_back(status, r[2 * k + 1]);
        }
    }
    return out;
}

int NativeController::eval(const Eigen::VectorXd& theta, double& u0) const {
    const auto r = eval_many({theta});
    u0 = r[0].second;
    return r[0].first;
}

std::pair<double, double> NativeController::time_calls(const std::vector<Eigen::VectorXd>& given, long calls) const {
    const std::vector<Eigen::VectorXd> thetas = sent(given);
    const int d = n_theta_ + (rope_ ? 1 : 0);
    const std::size_t n =
        std::min(thetas.size(), runner_doubles / std::max<std::size_t>(2, static_cast<std::size_t>(d)));
    if (n == 0 || calls < 1 || calls > 0xFFFFFFFFL) throw InputError("controller " + prefix_ + ": nothing to time");
    const std::uint32_t k = static_cast<std::uint32_t>(calls);
    const std::vector<double> r =
        process_->call('T', static_cast<std::uint32_t>(n), flatten(thetas, 0, n, d), 2, &k, 600);
    return {r[0] * 1e-9 / static_cast<double>(calls), r[1] * 1e-9};
}

Controller in_the_loop(const NativeController& c, std::function<void(int)> on_status) {
    return [c, on_status](const Eigen::Vector4d& theta) {
        double u0 = 0;
        const int status = c.eval(theta, u0);
        if (on_status) on_status(status);
        if (!std::isfinite(u0)) {  // the runtime never returns one: the tables were edited
            std::ostringstream m;
            m << "controller " << c.prefix() << " returned u0 = " << u0 << " at theta = (" << theta.transpose()
              << "): not a force";
            throw InputError(m.str());
        }
        return u0;
    };
}

RopeController rope_in_the_loop(const NativeController& family, std::function<void(int)> on_status) {
    return [family, on_status](const Eigen::Vector4d& theta, double l) {
        Eigen::VectorXd t(5);
        t << theta, l;
        double u0 = 0;
        const int status = family.eval(t, u0);
        if (on_status) on_status(status);
        if (!std::isfinite(u0))
            throw InputError("controller " + family.prefix() + " returned u0 = " + std::to_string(u0) +
                             " at l = " + std::to_string(l) + ": not a force");
        return u0;
    };
}

}  // namespace empcc
