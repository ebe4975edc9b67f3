#include "tools/controller_dir.hpp"

#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/text.hpp"

#include <elf.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <set>
#include <sstream>
#include <vector>

namespace empcc {

std::string shown_text(const std::string& s) {
    std::string out;
    for (const char c : s.substr(0, 80)) out += control_byte(c) ? hex_byte(c) : std::string(1, c);
    return out;
}

std::map<std::string, std::string> parse_manifest(const std::string& text, const std::string& what) {
    std::istringstream lines(text);
    std::map<std::string, std::string> hashes;
    for (std::string line; std::getline(lines, line);) {
        std::istringstream fields(line);
        std::string hash, name, rest;
        if (!(fields >> hash >> name) || (fields >> rest) || !is_text_hash(hash))
            throw InputError(what + ": empcc_manifest.txt: line '" + shown_text(line) +
                             "' is not '<16 hex digits>  <file name>'");
        if (!hashes.emplace(name, hash).second)
            throw InputError(what + ": empcc_manifest.txt lists " + shown_text(name) + " twice");
    }
    return hashes;
}

bool same_but_comment(const std::string& have, const std::string& want, const std::string& marker) {
    const std::size_t m = want.find(marker);
    if (m == std::string::npos) return have == want;
    const std::string head = want.substr(0, m), tail = want.substr(m + marker.size());
    if (have.size() < head.size() + tail.size() || have.compare(0, head.size(), head) != 0 ||
        have.compare(have.size() - tail.size(), tail.size(), tail) != 0)
        return false;
    std::istringstream middle(have.substr(head.size(), have.size() - head.size() - tail.size()));
    // Lines as c_comment_text writes them: printable ASCII (no carriage return, which GCC takes
    // for a line end), no "*/", no backslash at the end (a line splice) and no "??" (a trigraph,
    // ??/ a backslash), so that nothing there can end the comment.
    for (std::string line; std::getline(middle, line);)
        if (line.compare(0, 3, " * ") != 0 || line.find("*/") != std::string::npos || line.back() == '\\' ||
            line.find("??") != std::string::npos ||
            !std::all_of(line.begin(), line.end(), [](char ch) { return ch >= 0x20 && ch < 0x7f; }))
            return false;
    return true;
}

namespace {

// Sections a compiled controller may hold (name, or name followed by '.'): code, constants,
// data, unwind tables and the assembler's notes. Anything else (init and fini arrays, ctors,
// LTO bytecode a linker plugin would compile instead, a section named like a loader table) is
// not what the emitted C compiles to.
bool allowed_section(const std::string& name, std::uint32_t type) {
    for (const char* kind : {".text", ".rodata", ".data", ".bss"}) {
        const std::size_t n = std::strlen(kind);
        if (name.compare(0, n, kind) == 0 && (name.size() == n || name[n] == '.'))
            return type == SHT_PROGBITS || type == SHT_NOBITS;
    }
    if (name == ".eh_frame") return type == SHT_PROGBITS || type == SHT_X86_64_UNWIND;
    if (name == ".comment" || name == ".note.GNU-stack") return type == SHT_PROGBITS;
    if (name == ".note.gnu.property") return type == SHT_NOTE;
    if (name == ".symtab") return type == SHT_SYMTAB;
    if (name == ".strtab" || name == ".shstrtab") return type == SHT_STRTAB;
    if (name == ".llvm_addrsig") return type == 0x6fff4c03;  // clang's SHT_LLVM_ADDRSIG: a linker hint
    return name.empty() && type == SHT_NULL;
}

// Relocation types that make the loader call code (IFUNC results).
bool calls_code(std::uint32_t type, std::uint16_t machine) {
    return (machine == EM_X86_64 && type == R_X86_64_IRELATIVE) ||
           (machine == EM_AARCH64 && type == R_AARCH64_IRELATIVE);
}

}  // namespace

std::string object_problem(const std::string& o, const std::string& prefix) {
    const auto in = [&o](std::uint64_t off, std::uint64_t size) { return off <= o.size() && size <= o.size() - off; };
    if (!in(0, sizeof(Elf64_Ehdr)) || std::memcmp(o.data(), ELFMAG, SELFMAG) != 0 || o[EI_CLASS] != ELFCLASS64)
        return "not a 64-bit ELF object";
    Elf64_Ehdr eh;
    std::memcpy(&eh, o.data(), sizeof eh);
    if (eh.e_type != ET_REL || eh.e_shentsize != sizeof(Elf64_Shdr) ||
        !in(eh.e_shoff, std::uint64_t(eh.e_shnum) * sizeof(Elf64_Shdr)) || eh.e_shstrndx >= eh.e_shnum)
        return "a malformed object file";
    std::vector<Elf64_Shdr> sh(eh.e_shnum);
    std::memcpy(sh.data(), o.data() + eh.e_shoff, sh.size() * sizeof(Elf64_Shdr));
    const auto str = [&](const Elf64_Shdr& tab, std::uint32_t off) -> std::string {
        if (!in(tab.sh_offset, tab.sh_size) || off >= tab.sh_size) return "?";
        const char* s = o.data() + tab.sh_offset + off;
        return std::string(s, strnlen(s, tab.sh_size - off));
    };
    const auto name_of = [&](std::size_t k) { return str(sh[eh.e_shstrndx], sh[k].sh_name); };
    static const std::set<std::string> allowed_undefined = {"memcpy", "memset", "memmove", "_GLOBAL_OFFSET_TABLE_"};
    // The globals of the emitted C (its one function) and of the host adapter.
    std::set<std::string> allowed_global = {prefix + "_mpc_eval"};
    for (const char* f :
         {"n_theta", "real_code", "ts", "alpha", "u_min", "u_max", "u_safe", "box_lo", "box_hi", "eval"})
        allowed_global.insert(std::string("empcc_host_") + f);
    for (std::size_t k = 0; k < sh.size(); ++k) {
        const Elf64_Shdr& s = sh[k];
        const std::string name = name_of(k);
        if (s.sh_type == SHT_RELA) {  // relocations of an allowed section, not loaded themselves
            if (s.sh_info >= sh.size() || (s.sh_flags & SHF_ALLOC) || name != ".rela" + name_of(s.sh_info) ||
                !allowed_section(name_of(s.sh_info), sh[s.sh_info].sh_type) || s.sh_entsize != sizeof(Elf64_Rela) ||
                !in(s.sh_offset, s.sh_size))
                return "a section " + name + " (not the relocations of code or data)";
            for (std::uint64_t r = 0; r < s.sh_size / sizeof(Elf64_Rela); ++r) {
                Elf64_Rela rel;
                std::memcpy(&rel, o.data() + s.sh_offset + r * sizeof(Elf64_Rela), sizeof rel);
                if (calls_code(static_cast<std::uint32_t>(ELF64_R_TYPE(rel.r_info)), eh.e_machine))
                    return "a relocation in " + name + " that runs code at load";
            }
            continue;
        }
        if (!allowed_section(name, s.sh_type))
            return "a section " + name + " (code run at load or exit, or not compiled C)";
        if (s.sh_type != SHT_SYMTAB) continue;
        if (s.sh_link >= sh.size() || s.sh_entsize != sizeof(Elf64_Sym) || !in(s.sh_offset, s.sh_size))
            return "a malformed symbol table";
        for (std::uint64_t k2 = 0; k2 < s.sh_size / sizeof(Elf64_Sym); ++k2) {
            Elf64_Sym sym;
            std::memcpy(&sym, o.data() + s.sh_offset + k2 * sizeof(Elf64_Sym), sizeof sym);
            const std::string sname = str(sh[s.sh_link], sym.st_name);
            const int bind = ELF64_ST_BIND(sym.st_info), type = ELF64_ST_TYPE(sym.st_info);
            if (type == STT_GNU_IFUNC) return "an IFUNC symbol " + sname + " (code run at load)";
            if (type == STT_TLS) return "a thread-local symbol " + sname;
            if (sym.st_shndx == SHN_UNDEF) {
                if (!sname.empty() && !allowed_undefined.count(sname))
                    return "an undefined symbol " + sname + " (the emitted C needs no library function)";
            } else if (bind != STB_LOCAL && !allowed_global.count(sname)) {
                return "a global symbol " + sname + " (the emitted C defines " + prefix + "_mpc_eval only)";
            }
        }
    }
    return {};
}

}  // namespace empcc
