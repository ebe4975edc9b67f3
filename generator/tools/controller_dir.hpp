// Internal: what a controller directory is checked for before its code runs (native.cpp), as
// functions of bytes alone, so that the fuzz targets can reach them without a compiler.
#pragma once
#include "core/text.hpp"  // define_string, define_value

#include <map>
#include <string>

namespace empcc {

// A value from a controller's file as a message quotes it: its first 80 bytes, control bytes
// as \xHH (a hostile file's bytes reach the messages, and through them a terminal).
std::string shown_text(const std::string& s);

// The manifest's lines "<16 hex digits>  <name>" as name -> hash; InputError naming `what` and
// the first line that is not one, or a name listed twice.
std::map<std::string, std::string> parse_manifest(const std::string& text, const std::string& what);

// have is want with its line `marker` replaced by comment lines as c_comment_text writes them
// (" * " then printable ASCII without "*/", "??" or a final backslash), which cannot end it.
bool same_but_comment(const std::string& have, const std::string& want, const std::string& marker);

// Why a compiled controller object (a 64-bit ELF relocatable file) cannot be run, "" if it can.
// What the emitted C and its host adapter compile to is listed, everything else refused: only
// code, constant, data and unwind sections (no init or fini arrays, ctors, LTO bytecode or loader
// tables) and their relocations (none that calls code at load), no IFUNC or thread-local
// symbol, no global but <prefix>_mpc_eval and the adapter's empcc_host_* functions (nothing that
// could interpose on the sandbox's own calls or the C runtime's start), and no undefined symbol
// but memcpy, memset, memmove (the emitted C needs no library).
std::string object_problem(const std::string& object, const std::string& prefix);

}  // namespace empcc
