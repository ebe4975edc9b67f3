#include "core/files.hpp"

#include "core/error.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <random>
#include <set>
#include <streambuf>

namespace empcc {
namespace {

namespace fs = std::filesystem;

constexpr const char* temp_suffix = ".empcc-tmp";

std::string reason(int err) { return std::strerror(err); }

// The inputs of the claims alive, by (device, inode): no commit replaces one.
using FileId = std::pair<unsigned long long, unsigned long long>;
std::mutex inputs_mutex;
std::multiset<FileId> protected_inputs;

bool is_protected(const struct stat& st) {
    const std::lock_guard<std::mutex> lock(inputs_mutex);
    return protected_inputs.count(
               {static_cast<unsigned long long>(st.st_dev), static_cast<unsigned long long>(st.st_ino)}) > 0;
}

// 8 random hex digits: a name no one can plant in advance.
std::string random_tag() {
    thread_local std::mt19937_64 rng{std::random_device{}()};
    char tag[16];
    std::snprintf(tag, sizeof tag, "%08llx", static_cast<unsigned long long>(rng() & 0xffffffffULL));
    return tag;
}

// p absolute and resolved as far as it exists, without a trailing separator.
fs::path resolved(const fs::path& p) {
    std::error_code ec;
    fs::path r = fs::weakly_canonical(fs::absolute(p, ec), ec);
    if (ec) r = fs::absolute(p).lexically_normal();
    if (!r.has_filename() && r.has_parent_path()) r = r.parent_path();
    return r;
}

bool within(const fs::path& p, const fs::path& dir) {
    return std::mismatch(dir.begin(), dir.end(), p.begin(), p.end()).first == dir.end();
}

// p absolute and lexically normal (no symlink followed), without a trailing separator: the
// name a run writes by, compared with the claimed directories.
fs::path lexical(const fs::path& p) {
    fs::path r = fs::absolute(p).lexically_normal();
    if (!r.has_filename() && r.has_parent_path()) r = r.parent_path();
    return r;
}

// The directories of the claims alive, by the name their run writes below (lexical).
std::multiset<std::string> claimed_dirs;

// Every directory from the outermost claimed directory containing dir (exclusive) down to dir
// (inclusive) checked to be a directory and not a symlink, so no file of the run is written
// through a symlink planted below its output (a claimed directory's own name may be one: the
// user chose it); create: missing ones are made with mkdir, which never follows a symlink at
// the name it makes. Outside every claim: created (create) as any path, nothing checked.
void walk_below_claim(const fs::path& dir, bool create) {
    const fs::path target = lexical(dir);
    fs::path top;
    {
        const std::lock_guard<std::mutex> lock(inputs_mutex);
        for (const std::string& c : claimed_dirs)
            if (within(target, c) && (top.empty() || within(top, c))) top = c;
    }
    if (top.empty()) {
        std::error_code ec;
        if (create) fs::create_directories(target, ec);
        if (ec) throw InputError(dir.string() + ": cannot create the directory (" + ec.message() + ")");
        return;
    }
    fs::path d = top;
    for (auto it = std::mismatch(top.begin(), top.end(), target.begin(), target.end()).second; it != target.end();
         ++it) {
        d /= *it;
        struct stat st {};
        if (::lstat(d.c_str(), &st) != 0) {
            if (errno != ENOENT || !create) return;  // the open or rename below it reports the reason
            if (::mkdir(d.c_str(), 0777) != 0 && errno != EEXIST)
                throw InputError(d.string() + ": cannot create the directory (" + reason(errno) + ")");
            if (::lstat(d.c_str(), &st) != 0)
                throw InputError(d.string() + ": cannot create the directory (" + reason(errno) + ")");
        }
        if (S_ISLNK(st.st_mode))
            throw InputError(d.string() + ": is a symbolic link inside the output directory " + top.string() +
                             ": nothing is written through it (remove it, or choose another output directory)");
        if (!S_ISDIR(st.st_mode))
            throw InputError(d.string() + ": is not a directory, inside the output directory " + top.string());
    }
}

}  // namespace

// The temporary's bytes through a buffer; the first failing write's errno kept for commit.
struct AtomicFile::Stream : std::streambuf {
    int fd;
    int error = 0;
    char buffer[1 << 16];
    std::ostream os;

    explicit Stream(int f) : fd(f), os(this) { setp(buffer, buffer + sizeof buffer); }
    bool drain() {
        for (char* p = pbase(); p < pptr() && error == 0;) {
            const ssize_t n = ::write(fd, p, static_cast<std::size_t>(pptr() - p));
            if (n < 0 && errno == EINTR) continue;
            if (n < 0)
                error = errno;
            else
                p += n;
        }
        setp(buffer, buffer + sizeof buffer);
        return error == 0;
    }
    int overflow(int c) override {
        if (!drain()) return traits_type::eof();
        if (c != traits_type::eof()) {
            *pptr() = static_cast<char>(c);
            pbump(1);
        }
        return traits_type::not_eof(c);
    }
    int sync() override { return drain() ? 0 : -1; }
};

AtomicFile::AtomicFile(const std::string& path) : path_(path) {
    const fs::path p(path);
    const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
    walk_below_claim(dir, false);
    for (int attempt = 0; attempt < 100 && fd_ < 0; ++attempt) {
        temp_ = (dir / (p.filename().string() + "." + random_tag() + temp_suffix)).string();
        // O_EXCL: a fresh file or nothing; never an existing file or a symlink's target.
        fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
        if (fd_ < 0 && errno != EEXIST)
            throw InputError(path + ": cannot create a temporary file next to it (" + reason(errno) + ")");
    }
    if (fd_ < 0) throw InputError(path + ": cannot create a temporary file next to it (every name tried exists)");
    stream_ = std::make_unique<Stream>(fd_);
}

AtomicFile::~AtomicFile() {
    if (committed_) return;
    if (fd_ >= 0) ::close(fd_);
    ::unlink(temp_.c_str());
}

std::ostream& AtomicFile::out() { return stream_->os; }

void AtomicFile::commit() {
    const auto fail = [&](const std::string& what) {
        if (fd_ >= 0) ::close(fd_);
        fd_ = -1;
        ::unlink(temp_.c_str());
        committed_ = true;  // nothing left to remove
        throw InputError(path_ + ": " + what);
    };
    stream_->os.flush();
    if (!stream_->drain()) fail("cannot write (" + reason(stream_->error) + ")");
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) fail("cannot write (" + reason(errno) + ")");
    struct stat st {};
    if (::lstat(path_.c_str(), &st) == 0 && is_protected(st)) fail("is an input of this run: not replaced");
    // again just before the rename: a symlink planted since the temporary was made
    const fs::path p(path_);
    try {
        walk_below_claim(p.parent_path().empty() ? fs::path(".") : p.parent_path(), false);
    } catch (const InputError& e) {
        fail(std::string("not replaced: ") + e.what());
    }
    if (::rename(temp_.c_str(), path_.c_str()) != 0) {
        const int err = errno;  // before the cleanup's calls change it
        fail("cannot rename the written file into place (" + reason(err) + ")");
    }
    committed_ = true;
}

void write_file(const std::string& path, const std::string& text) {
    AtomicFile f(path);
    f.out() << text;
    f.commit();
}

void make_directories(const std::string& dir) { walk_below_claim(dir, true); }

void write_files(const std::string& dir, const std::vector<GeneratedFile>& files) {
    make_directories(dir);
    std::vector<std::unique_ptr<AtomicFile>> temps;
    for (const GeneratedFile& f : files) {
        temps.push_back(std::make_unique<AtomicFile>((fs::path(dir) / f.name).string()));
        temps.back()->out() << f.text;
    }
    for (const auto& t : temps) t->commit();
}

bool is_temporary_name(const std::string& name) {
    const std::string s = temp_suffix;
    return name.size() > s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0;
}

OutputClaim::OutputClaim(const std::string& option, const std::string& path, bool is_dir,
                         const std::vector<std::string>& inputs) {
    const std::string named = option + " " + path;
    const fs::path out = resolved(path);
    for (const std::string& in : inputs) {
        if (in.empty()) continue;
        const fs::path abs = fs::absolute(in);
        // the name itself (a symlink there would be replaced) and the file it leads to
        for (const fs::path& p : {resolved(abs.parent_path()) / abs.filename(), resolved(abs)}) {
            if (is_dir && within(p, out))
                throw InputError(
                    in + ": an input of this run lies in the output directory " + named +
                    ", whose files the run replaces: choose another output directory or move the file out");
            if (!is_dir && p == out)
                throw InputError(named + ": is the input " + in + " itself: choose another output file");
        }
    }

    // A claim inside another's directory (simulate's controller) is refused where a symlink
    // leads out of the outer one.
    const fs::path written = is_dir ? lexical(path) : lexical(path).parent_path();
    walk_below_claim(written, false);
    const fs::path dir = is_dir ? out : out.parent_path();
    std::error_code ec;
    for (fs::path d = dir; !d.empty() && !fs::exists(d, ec); d = d.parent_path())
        created_.insert(created_.begin(), d.string());
    fs::create_directories(dir, ec);
    if (ec) {
        created_.clear();
        throw InputError(named + ": cannot create the directory " + dir.string() + " (" + ec.message() + ")");
    }
    // Refused without the lock: what was made here may be another run's by now (it made the
    // same directory a moment later and holds it), so it stays.
    const auto give_up = [&](const std::string& what) {
        if (fd_ >= 0) ::close(fd_);
        fd_ = -1;
        throw InputError(what);
    };
    // Locked, then checked to be still the directory at that path (not removed or replaced by
    // a run that was ending meanwhile); a file system without flock gets no lock.
    for (int attempt = 0; attempt < 10; ++attempt) {
        fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
        if (fd_ < 0) give_up(named + ": cannot open the directory " + dir.string() + " (" + reason(errno) + ")");
        if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
            if (errno == EWOULDBLOCK)
                give_up(named + ": another empcc run is writing into " + dir.string() +
                        " (it holds the directory's lock): wait for it to end, or choose another output");
            break;
        }
        struct stat held {
        }, now{};
        if (::fstat(fd_, &held) == 0 && ::stat(dir.c_str(), &now) == 0 && held.st_dev == now.st_dev &&
            held.st_ino == now.st_ino)
            break;
        ::close(fd_);
        fd_ = -1;
        fs::create_directories(dir, ec);
    }
    if (fd_ < 0) give_up(named + ": the directory " + dir.string() + " keeps being replaced");

    const std::lock_guard<std::mutex> lock(inputs_mutex);
    dir_ = written.string();
    claimed_dirs.insert(dir_);
    for (const std::string& in : inputs) {
        struct stat st {};
        if (in.empty() || ::stat(in.c_str(), &st) != 0) continue;
        inputs_.emplace_back(static_cast<unsigned long long>(st.st_dev), static_cast<unsigned long long>(st.st_ino));
        protected_inputs.insert(inputs_.back());
    }
}

OutputClaim::~OutputClaim() {
    {
        const std::lock_guard<std::mutex> lock(inputs_mutex);
        for (const FileId& id : inputs_) protected_inputs.erase(protected_inputs.find(id));
        if (!dir_.empty()) claimed_dirs.erase(claimed_dirs.find(dir_));
    }
    // Directories made for a run that wrote nothing go again (rmdir removes only empty ones),
    // while the lock is held: a run that opened it meanwhile finds it gone and starts afresh.
    for (auto it = created_.rbegin(); it != created_.rend(); ++it) ::rmdir(it->c_str());
    if (fd_ >= 0) ::close(fd_);
}

}  // namespace empcc
