// Every file the tool writes goes through here: a temporary created exclusively in the target's
// own directory (O_CREAT | O_EXCL | O_NOFOLLOW, a random name), so nothing planted at a
// predictable name (a symlink, a file of another user) is written through, then renamed onto
// the target, so a reader sees the old file or the new one, never half of one. A run claims
// its output (OutputClaim) before any work: no input may lie in it, and no other empcc may
// write into the same directory at the same time.
#pragma once
#include <memory>
#include <ostream>
#include <string>
#include <vector>

namespace empcc {

struct GeneratedFile {
    std::string name;  // relative to the output directory
    std::string text;
};

// A file being written: a fresh temporary next to `path` (InputError naming path if it cannot be
// created), renamed onto path by commit(), removed by the destructor if not committed. Below a
// claimed output directory, a symlink among the directories between it and path is an
// InputError naming it, when the temporary is made and again before the rename.
class AtomicFile {
  public:
    explicit AtomicFile(const std::string& path);
    ~AtomicFile();
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    std::ostream& out();
    // The temporary's name, for a program that writes it itself (gnuplot's PNG).
    const std::string& temp_path() const { return temp_; }
    // Flushes and closes the temporary and renames it onto path. InputError with the system's
    // reason if a write failed or the rename did, or if path is an input of this run
    // (OutputClaim); the temporary is removed then.
    void commit();

  private:
    struct Stream;
    std::string path_, temp_;
    int fd_ = -1;
    std::unique_ptr<Stream> stream_;
    bool committed_ = false;
};

// path's content replaced by text (AtomicFile).
void write_file(const std::string& path, const std::string& text);

// dir and its missing parents created. Inside a claimed output directory (OutputClaim) each
// directory below the claimed one is made with mkdir, never through a symlink, and an existing
// symlink or non-directory there is an InputError naming it: a symlink planted at, e.g.,
// OUT/explore would otherwise take the run's files elsewhere. AtomicFile checks the same.
void make_directories(const std::string& dir);

// The files into dir (make_directories): every one written to its temporary first, then all
// renamed, so a failure while writing leaves none of them changed; a rename failing part-way
// leaves the files renamed before it replaced (a controller's manifest, written last, tells a
// complete set from such a one).
void write_files(const std::string& dir, const std::vector<GeneratedFile>& files);

// True for the names of this module's temporaries (a leftover of a killed run).
bool is_temporary_name(const std::string& file_name);

// The output of one run, claimed for as long as the object lives. option ("-o") and path name it
// in messages; path is a directory (is_dir) or a file, whose directory is then claimed.
//   - InputError naming the file if one of `inputs` ("" entries skipped) lies in the output: the
//     file itself, or (a directory) anywhere below it, by its path or where it leads;
//   - the directory is created if missing (and removed again, if still empty, when the claim
//     ends: a run refused later leaves nothing), then locked (flock LOCK_EX on its own
//     descriptor, no lock file): InputError naming it while another empcc holds it;
//   - the inputs are recorded, and AtomicFile::commit refuses to replace any of them (by
//     device and inode) as long as the claim lives;
//   - the directory is recorded by the name the run writes by: no file below it is written
//     through a symlink below it (make_directories, AtomicFile); a claim inside another's
//     directory is refused where such a symlink lies between the two.
class OutputClaim {
  public:
    OutputClaim(const std::string& option, const std::string& path, bool is_dir,
                const std::vector<std::string>& inputs);
    ~OutputClaim();
    OutputClaim(const OutputClaim&) = delete;
    OutputClaim& operator=(const OutputClaim&) = delete;

  private:
    int fd_ = -1;
    std::string dir_;  // the claimed directory, absolute, lexically normal
    std::vector<std::string> created_;  // directories made here, deepest last
    std::vector<std::pair<unsigned long long, unsigned long long>> inputs_;  // (device, inode)
};

}  // namespace empcc
