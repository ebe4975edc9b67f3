#include "core/gnuplot.hpp"

#include "core/error.hpp"
#include "core/files.hpp"
#include "core/text.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <filesystem>

extern char** environ;

namespace empcc {
namespace {

// A relative path as ./path: no leading '-' (an option) or special name.
std::string anchored(const std::string& path) { return std::filesystem::path(path).is_absolute() ? path : "./" + path; }

// gnuplot script, its output merged into ours: its exit status, -1 if it cannot be started.
int run_gnuplot_process(const std::string& script) {
    const std::string arg = anchored(script);
    char name[] = "gnuplot";
    char* argv[] = {name, const_cast<char*>(arg.c_str()), nullptr};
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
    std::fflush(nullptr);
    pid_t pid = 0;
    const int err = posix_spawnp(&pid, "gnuplot", &actions, nullptr, argv, environ);
    posix_spawn_file_actions_destroy(&actions);
    if (err != 0) return -1;
    int status = 0;
    while (waitpid(pid, &status, 0) < 0)
        if (errno != EINTR) return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

}  // namespace

std::string gnuplot_quote(const std::string& s) {
    std::string q = "'";
    for (const char c : s) {
        if (c == '\'') {
            q += "''";
        } else if (control_byte(c)) {
            q += hex_byte(c);
        } else {
            q += c;
        }
    }
    return q + "'";
}

std::string gnuplot_file(const std::string& path) {
    if (std::any_of(path.begin(), path.end(), control_byte))
        throw InputError(path + ": a path with a control character cannot be given to gnuplot");
    return gnuplot_quote(anchored(path));
}

void run_gnuplot(const std::string& commands, const std::string& png, int width, int height) {
    // The PNG is gnuplot's output into a temporary created here (so gnuplot opens no name anyone
    // could have planted), the script a temporary that goes with this call.
    AtomicFile out(png), script(png + ".gp");
    script.out() << "set terminal pngcairo size " << width << "," << height << "\nset output "
                 << gnuplot_file(out.temp_path()) << "\n"
                 << commands;
    script.out().flush();
    if (!script.out()) throw InputError(png + ": cannot write the plot script next to it");
    const int rc = run_gnuplot_process(script.temp_path());
    if (rc != 0)
        throw InputError(png + ": gnuplot failed or is missing (Debian: gnuplot-nox), exit status " +
                         std::to_string(rc));
    out.commit();
}

}  // namespace empcc
