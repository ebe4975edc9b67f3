#include "tools/controller_dir.hpp"

#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/text.hpp"

#include <elf.h>

#include <algorithm>
#include <cmath>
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

bool is_family_config(const std::string& text, const std::string& prefix) {
    return define_string(text, prefix_guard(prefix) + "_MPC_REPRESENTATION") == "family";
}

namespace {

// InputError naming the family config's macro and its value.
[[noreturn]] void bad_family(const std::string& what, const std::string& prefix, const std::string& macro,
                             const std::string& value, const std::string& why) {
    throw InputError(what + ": " + prefix + "_mpc_config.h: " + macro + " = '" + shown_text(value) + "': " + why);
}

std::string list_text(const std::vector<double>& xs) {
    std::string out;
    for (double x : xs) out += (out.empty() ? "" : ", ") + exact_text(x);
    return out;
}

}  // namespace

FamilyConfig parse_family_config(const std::string& text, const std::string& prefix, std::size_t max_members,
                                 const std::string& what) {
    const std::string g = prefix_guard(prefix) + "_MPC_";
    FamilyConfig f;
    const std::string n_text = define_value(text, g + "FAMILY_N");
    if (n_text.empty() || n_text.size() > 4 || n_text.find_first_not_of("0123456789") != std::string::npos ||
        std::stoul(n_text) < 2 || std::stoul(n_text) > max_members)
        bad_family(what, prefix, g + "FAMILY_N", n_text,
                   "not a number of members from 2 to " + std::to_string(max_members));
    const std::size_t n = std::stoul(n_text);
    std::string names;
    for (std::size_t k = 0; k < n; ++k) {
        f.members.push_back(prefix + "_l" + std::to_string(k));
        names += (k ? " " : "") + f.members.back();
    }
    const std::string stated = define_string(text, g + "FAMILY_MEMBERS");
    if (stated != names)
        bad_family(what, prefix, g + "FAMILY_MEMBERS", stated, "the members of " + n_text + " are " + names);
    f.scheduling = define_string(text, g + "SCHEDULING");
    if (f.scheduling != "select" && f.scheduling != "blend")
        bad_family(what, prefix, g + "SCHEDULING", f.scheduling, "must be select or blend");
    const auto scalar = [&](const std::string& macro) {
        const std::vector<double> v = define_list(text, g + macro, what);
        if (v.size() != 1 || !std::isfinite(v[0]) || !(v[0] > 0))
            bad_family(what, prefix, g + macro, define_value(text, g + macro), "not a positive rope length");
        return v[0];
    };
    f.rope_min = scalar("ROPE_MIN");
    f.rope_max = scalar("ROPE_MAX");
    f.design_rope = scalar("DESIGN_ROPE");
    if (!(f.rope_min < f.rope_max) || f.design_rope < f.rope_min || f.design_rope > f.rope_max)
        bad_family(what, prefix, g + "ROPE_MIN, ROPE_MAX, DESIGN_ROPE",
                   list_text({f.rope_min, f.rope_max, f.design_rope}),
                   "not ROPE_MIN < ROPE_MAX with DESIGN_ROPE between");
    f.ropes = define_list(text, g + "ROPE_LIST", what);
    f.alphas = define_list(text, g + "ALPHA_LIST", what);
    bool ropes_ok = f.ropes.size() == n;
    for (std::size_t k = 0; ropes_ok && k < n; ++k)
        ropes_ok = f.ropes[k] >= f.rope_min && f.ropes[k] <= f.rope_max && (k == 0 || f.ropes[k - 1] < f.ropes[k]);
    if (!ropes_ok)
        bad_family(what, prefix, g + "ROPE_LIST", list_text(f.ropes),
                   "not " + n_text + " strictly increasing rope lengths in [ROPE_MIN, ROPE_MAX]");
    if (f.alphas.size() != n ||
        !std::all_of(f.alphas.begin(), f.alphas.end(), [](double a) { return std::isfinite(a) && a > 0; }))
        bad_family(what, prefix, g + "ALPHA_LIST", list_text(f.alphas), "not " + n_text + " positive jog steps");
    f.switches = define_list(text, g + "SWITCH_LIST", what);
    const bool select = f.scheduling == "select";
    bool switches_ok = f.switches.size() == (select ? n - 1 : 0);
    for (std::size_t k = 0; switches_ok && k < f.switches.size(); ++k)
        switches_ok = f.ropes[k] < f.switches[k] && f.switches[k] <= f.ropes[k + 1];
    if (!switches_ok)
        bad_family(
            what, prefix, g + "SWITCH_LIST", list_text(f.switches),
            select ? "not one switch point in (l_k, l_(k+1)] between each two members" : "a blended family has none");
    return f;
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

namespace {

// The adapter's functions (templates/host_shim.c.in, host_family_shim.c.in).
std::set<std::string> adapter_globals() {
    std::set<std::string> g;
    for (const char* f :
         {"n_theta", "real_code", "ts", "alpha", "alpha_at", "u_min", "u_max", "u_safe", "box_lo", "box_hi", "eval"})
        g.insert(std::string("empcc_host_") + f);
    return g;
}

}  // namespace

ObjectSymbols controller_symbols(const std::string& prefix) {
    ObjectSymbols s{adapter_globals(), {}};
    s.globals.insert(prefix + "_mpc_eval");
    return s;
}

ObjectSymbols family_symbols(const std::string& prefix, const std::vector<std::string>& members) {
    ObjectSymbols s{adapter_globals(), {}};
    s.globals.insert(prefix + "_mpc_eval");
    s.globals.insert(prefix + "_mpc_alpha");
    for (const std::string& m : members) s.undefined.insert(m + "_mpc_eval");
    return s;
}

ObjectSymbols member_symbols(const std::string& member) { return ObjectSymbols{{member + "_mpc_eval"}, {}}; }

std::string object_problem(const std::string& o, const std::string& prefix) {
    return object_problem(o, controller_symbols(prefix));
}

std::string object_problem(const std::string& o, const ObjectSymbols& allowed) {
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
    static const std::set<std::string> library = {"memcpy", "memset", "memmove", "_GLOBAL_OFFSET_TABLE_"};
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
                if (!sname.empty() && !library.count(sname) && !allowed.undefined.count(sname))
                    return "an undefined symbol " + sname + " (the emitted C needs no library function)";
            } else if (bind != STB_LOCAL && !allowed.globals.count(sname)) {
                std::string emitted;  // the allowed globals but the adapter's
                for (const std::string& g : allowed.globals)
                    if (g.compare(0, 11, "empcc_host_") != 0) emitted += (emitted.empty() ? "" : ", ") + g;
                return "a global symbol " + sname + " (the emitted C defines " + emitted + " only)";
            }
        }
    }
    return {};
}

namespace {

// A reader of a module's bytes: LEB128 integers and names, false once past the end.
struct WasmReader {
    const std::string& b;
    std::size_t at = 0, end = 0;
    bool ok = true;

    unsigned char byte() {
        if (at >= end) return ok = false, 0;
        return static_cast<unsigned char>(b[at++]);
    }
    std::uint64_t leb() {
        std::uint64_t v = 0;
        for (int shift = 0; ok && shift < 35; shift += 7) {
            const unsigned char c = byte();
            v |= static_cast<std::uint64_t>(c & 0x7f) << shift;
            if (!(c & 0x80)) return v;
        }
        return ok = false, 0;
    }
    std::string name() {
        const std::uint64_t n = leb();
        if (!ok || n > end - at) return ok = false, std::string();
        std::string s = b.substr(at, n);
        at += n;
        return s;
    }
};

}  // namespace

std::string wasm_problem(const std::string& module, const std::set<std::string>& exports) {
    static const std::string magic("\0asm\1\0\0\0", 8);
    if (module.compare(0, 8, magic) != 0) return "no WebAssembly version 1 header";
    WasmReader r{module, 8, module.size()};
    std::set<std::string> found;
    while (r.ok && r.at < module.size()) {
        const unsigned id = r.byte();
        const std::uint64_t size = r.leb();
        if (!r.ok || size > module.size() - r.at) return "a section running past the end of the module";
        WasmReader sec{module, r.at, r.at + size};
        r.at += size;
        if (id == 2 && sec.leb() != 0) return "imports";
        if (id != 7) continue;
        for (std::uint64_t n = sec.leb(), k = 0; sec.ok && k < n; ++k) {
            const std::string name = sec.name();
            sec.byte();
            sec.leb();
            if (!found.insert(name).second) return "the export '" + shown_text(name) + "' twice";
        }
        if (!sec.ok) return "an export section running past its end";
    }
    if (!r.ok) return "a section running past the end of the module";
    for (const std::string& e : found)
        if (!exports.count(e)) return "the export '" + shown_text(e) + "'";
    for (const std::string& e : exports)
        if (!found.count(e)) return "no export '" + e + "'";
    return "";
}

}  // namespace empcc
