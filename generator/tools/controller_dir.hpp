// Internal: what a controller directory is checked for before its code runs (native.cpp), as
// functions of bytes alone, so that the fuzz targets can reach them without a compiler.
#pragma once
#include <map>
#include <string>

namespace empcc {

// The manifest's lines "<16 hex digits>  <name>" as name -> hash; InputError naming `what` and
// the first line that is not one, or a name listed twice.
std::map<std::string, std::string> parse_manifest(const std::string& text, const std::string& what);

// The value of `#define NAME "..."` on a line of its own; "" if there is none. (Comment text
// cannot start a line with it: the emitter escapes names and keeps comments on ` * ` lines.)
std::string define_string(const std::string& text, const std::string& name);

// Why a compiled controller object (a 64-bit ELF relocatable file) cannot be run, "" if it can:
// a section run at load or exit (.init_array, .ctors, .init, ... by name or type), an IFUNC
// symbol (its resolver runs at load), a global symbol outside `prefix`_ and empcc_host_ (it
// could interpose on the sandbox's own calls), or an undefined symbol other than memcpy,
// memset, memmove (the emitted C needs no library).
std::string object_problem(const std::string& object, const std::string& prefix);

}  // namespace empcc
