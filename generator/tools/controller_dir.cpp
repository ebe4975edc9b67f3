#include "tools/controller_dir.hpp"

#include "core/error.hpp"

#include <elf.h>

#include <cstdint>
#include <cstring>
#include <set>
#include <sstream>
#include <vector>

namespace empcc {

std::map<std::string, std::string> parse_manifest(const std::string& text, const std::string& what) {
    std::istringstream lines(text);
    std::map<std::string, std::string> hashes;
    for (std::string line; std::getline(lines, line);) {
        std::istringstream fields(line);
        std::string hash, name, rest;
        if (!(fields >> hash >> name) || (fields >> rest) || hash.size() != 16 ||
            hash.find_first_not_of("0123456789abcdef") != std::string::npos)
            throw InputError(what + ": empcc_manifest.txt: line '" + line.substr(0, 80) +
                             "' is not '<16 hex digits>  <file name>'");
        if (!hashes.emplace(name, hash).second)
            throw InputError(what + ": empcc_manifest.txt lists " + name.substr(0, 80) + " twice");
    }
    return hashes;
}

std::string define_string(const std::string& text, const std::string& name) {
    const std::string head = "#define " + name + " \"";
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);)
        if (line.compare(0, head.size(), head) == 0 && line.size() > head.size() && line.back() == '"')
            return line.substr(head.size(), line.size() - head.size() - 1);
    return {};
}


std::string object_problem(const std::string& o, const std::string& prefix) {
    const auto in = [&o](std::uint64_t off, std::uint64_t size) { return off <= o.size() && size <= o.size() - off; };
    if (!in(0, sizeof(Elf64_Ehdr)) || std::memcmp(o.data(), ELFMAG, SELFMAG) != 0 || o[EI_CLASS] != ELFCLASS64)
        return "not a 64-bit ELF object";
    Elf64_Ehdr eh;
    std::memcpy(&eh, o.data(), sizeof eh);
    if (eh.e_type != ET_REL || eh.e_shentsize != sizeof(Elf64_Shdr) || !in(eh.e_shoff, std::uint64_t(eh.e_shnum) * sizeof(Elf64_Shdr)) ||
        eh.e_shstrndx >= eh.e_shnum)
        return "a malformed object file";
    std::vector<Elf64_Shdr> sh(eh.e_shnum);
    std::memcpy(sh.data(), o.data() + eh.e_shoff, sh.size() * sizeof(Elf64_Shdr));
    const auto str = [&](const Elf64_Shdr& tab, std::uint32_t off) -> std::string {
        if (!in(tab.sh_offset, tab.sh_size) || off >= tab.sh_size) return "?";
        const char* s = o.data() + tab.sh_offset + off;
        return std::string(s, strnlen(s, tab.sh_size - off));
    };
    static const std::set<std::string> allowed_undefined = {"memcpy", "memset", "memmove", "_GLOBAL_OFFSET_TABLE_"};
    for (const Elf64_Shdr& s : sh) {
        const std::string name = str(sh[eh.e_shstrndx], s.sh_name);
        for (const char* init : {".init_array", ".fini_array", ".preinit_array", ".ctors", ".dtors"})
            if (name.compare(0, std::strlen(init), init) == 0) return "a section " + name + " (code run at load or exit)";
        if (name == ".init" || name == ".fini" || s.sh_type == SHT_INIT_ARRAY || s.sh_type == SHT_FINI_ARRAY ||
            s.sh_type == SHT_PREINIT_ARRAY)
            return "a section " + name + " (code run at load or exit)";
        if (s.sh_type != SHT_SYMTAB) continue;
        if (s.sh_link >= sh.size() || s.sh_entsize != sizeof(Elf64_Sym) || !in(s.sh_offset, s.sh_size))
            return "a malformed symbol table";
        for (std::uint64_t k = 0; k < s.sh_size / sizeof(Elf64_Sym); ++k) {
            Elf64_Sym sym;
            std::memcpy(&sym, o.data() + s.sh_offset + k * sizeof(Elf64_Sym), sizeof sym);
            const std::string sname = str(sh[s.sh_link], sym.st_name);
            const int bind = ELF64_ST_BIND(sym.st_info);
            if (ELF64_ST_TYPE(sym.st_info) == STT_GNU_IFUNC) return "an IFUNC symbol " + sname + " (code run at load)";
            if (sym.st_shndx == SHN_UNDEF) {
                if (!sname.empty() && !allowed_undefined.count(sname))
                    return "an undefined symbol " + sname + " (the emitted C needs no library function)";
            } else if (bind != STB_LOCAL && sname.compare(0, prefix.size() + 1, prefix + "_") != 0 &&
                       sname.compare(0, 11, "empcc_host_") != 0) {
                return "a global symbol " + sname + " outside the prefix " + prefix + "_";
            }
        }
    }
    return {};
}

}  // namespace empcc
