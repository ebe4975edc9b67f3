// Internal: what a controller directory is checked for before its code runs (native.cpp), as
// functions of bytes alone, so that the fuzz targets can reach them without a compiler.
#pragma once
#include "core/text.hpp"  // define_string, define_value

#include <map>
#include <set>
#include <string>
#include <vector>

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

// A controller family's config header (<prefix>_mpc_config.h, templates/family_mpc_config.h.in)
// as data: the members, named <prefix>_l0 ... <prefix>_l<N-1> in this order, their rope lengths
// (strictly increasing, in [rope_min, rope_max]) and jog steps (positive), the scheduling and
// its switch points (select: N - 1, switch point k in (l_k, l_(k+1)], so that member k is the
// one at l_k).
struct FamilyConfig {
    std::vector<std::string> members;
    std::string scheduling;  // "select" or "blend"
    double rope_min = 0, rope_max = 0, design_rope = 0;
    std::vector<double> ropes, alphas, switches;
};
// True if text is a family's config header (it states the representation "family").
bool is_family_config(const std::string& text, const std::string& prefix);
// The family config of prefix, checked as above, with at most max_members members; InputError
// naming what, the macro and its value otherwise.
FamilyConfig parse_family_config(const std::string& text, const std::string& prefix, std::size_t max_members,
                                 const std::string& what);

// Why a compiled controller object (a 64-bit ELF relocatable file) cannot be run, "" if it can.
// What the emitted C and its host adapter compile to is listed, everything else refused: only
// code, constant, data and unwind sections (no init or fini arrays, ctors, LTO bytecode or loader
// tables) and their relocations (none that calls code at load), no IFUNC or thread-local
// symbol, no global but <prefix>_mpc_eval and the adapter's empcc_host_* functions (nothing that
// could interpose on the sandbox's own calls or the C runtime's start), and no undefined symbol
// but memcpy, memset, memmove (the emitted C needs no library).
std::string object_problem(const std::string& object, const std::string& prefix);

// The symbols an object of a controller directory may define (non-local) and leave undefined
// (besides memcpy, memset and memmove).
struct ObjectSymbols {
    std::set<std::string> globals, undefined;
};
// A controller's object (<prefix>_mpc.c with templates/host_shim.c.in): <prefix>_mpc_eval and
// the adapter's empcc_host_* functions.
ObjectSymbols controller_symbols(const std::string& prefix);
// A family's (<prefix>_mpc.c with templates/host_family_shim.c.in): <prefix>_mpc_eval,
// <prefix>_mpc_alpha and the adapter's, calling each member's <member>_mpc_eval.
ObjectSymbols family_symbols(const std::string& prefix, const std::vector<std::string>& members);
// A family member's own object (<member>_mpc.c alone): <member>_mpc_eval only.
ObjectSymbols member_symbols(const std::string& member);
// object_problem with these symbols.
std::string object_problem(const std::string& object, const ObjectSymbols& allowed);

// Why a WebAssembly module compiled from a controller (empcc console) cannot go into the page, ""
// if it can: not a version 1 module, a section running past the end, any import (the emitted C
// needs nothing from its host, so an import is something the C was made to ask for), or exports
// other than exactly `exports` (by name).
std::string wasm_problem(const std::string& module, const std::set<std::string>& exports);

}  // namespace empcc
