# Worst-case stack of one function and everything it calls, from the disassembly of a linked
# Thumb firmware, libgcc included:
#   arm-none-eabi-objdump -d --no-show-raw-insn firmware.elf | awk -v root=fw_mpc_eval -f stack_bound.awk
# prints "<bytes> <bytes of root's own frame> <deepest call chain>", then a line "reach: ..." with
# every function root can enter (its code's share of the flash, libgcc's included). Per function: the bytes it
# pushes or subtracts from sp from its entry point on (libgcc's routines branch into the middle
# of each other, past the pushes there), plus the most of its callees': bl/blx targets, branches
# into another function, and the next function when the last instruction falls through into it.
# Pops are not subtracted, so a frame released before a tail call counts twice: an upper bound,
# exact for code that makes its calls inside its full frame (the generated controller's).
# Fails (exit 1) on recursion and on what it cannot bound: an indirect call, sp set from a
# register (but sp moved by a register loaded from the literal pool, a large frame: its word). -v indirect_targets="f g ...": every indirect call may enter any of these functions
# (a family's members, its only function pointers), and is bounded as a call of each.
function hex(s,    i, v) {
    v = 0
    for (i = 1; i <= length(s); ++i) v = 16 * v + index("0123456789abcdef", substr(s, i, 1)) - 1
    return v
}
# Bytes of a register list "{r4, r5, lr}" or "{d8-d9}" (d registers: 8 bytes each).
function list_bytes(ops,    body, n, i, parts, range, per, bytes) {
    body = ops
    sub(/^[^{]*\{/, "", body)
    sub(/\}.*/, "", body)
    per = body ~ /^d/ ? 8 : 4
    n = split(body, parts, /, */)
    bytes = 0
    for (i = 1; i <= n; ++i) {
        if (split(parts[i], range, "-") == 2) {
            gsub(/[^0-9]/, "", range[1])
            gsub(/[^0-9]/, "", range[2])
            bytes += per * (range[2] - range[1] + 1)
        } else bytes += per
    }
    return bytes
}
function fail(msg) {
    print "stack_bound: " msg > "/dev/stderr"
    failed = 1
    exit 1
}
# Bytes this instruction takes from the stack.
function decrement(mnem, ops,    m) {
    if (mnem ~ /^push/ || ((mnem ~ /^stmdb/ || mnem ~ /^stmfd/) && ops ~ /^sp!/)) return list_bytes(ops)
    if (mnem ~ /^vpush/ || (mnem ~ /^vstmdb/ && ops ~ /^sp!/)) return list_bytes(ops)
    if (mnem ~ /^str/ && match(ops, /\[sp, #-[0-9]+\]!/)) {
        m = substr(ops, RSTART + 7, RLENGTH - 9)
        return m + 0
    }
    if (mnem ~ /^subw?(\.w)?$/ && ops ~ /^sp, (sp, )?#[0-9]+/) {
        m = ops
        sub(/^sp, (sp, )?#/, "", m)
        return m + 0
    }
    if (ops ~ /^sp, / && mnem !~ /^(cmp|str|ldr|add|sub)/) fail(fn ": " mnem " " ops ": sp set from a register")
    if (ops ~ /^sp, (sp, )?r[0-9]+$/ && mnem ~ /^(add|sub)/) {
        # a frame past an immediate's range (ARMv6-M: 508 bytes): the register loaded from the
        # literal pool, whose word is read later (resolved at the end)
        m = ops
        sub(/^sp, (sp, )?/, "", m)
        if (!((fn, m) in literal)) fail(fn ": " mnem " " ops ": sp moved by a register")
        np += 1
        p_fn[np] = fn
        p_at[np] = a
        p_word[np] = literal[fn, m]
        p_sign[np] = mnem ~ /^add/ ? -1 : 1
        return 0
    }
    return 0
}
# The instruction ends the function: nothing falls through into the next one.
function leaves(mnem, ops) {
    if (mnem ~ /^b(\.n|\.w)?$/ || mnem == "bx") return 1
    if ((mnem ~ /^pop/ || mnem ~ /^ldm/) && ops ~ /pc\}/) return 1
    if (mnem ~ /^ldr(\.w)?$/ && ops ~ /^pc,/) return 1
    return 0
}
BEGIN { n_targets = split(indirect_targets, targets, " ") }
/^[0-9a-f]+ <[^>]+>:$/ {
    fn = substr($2, 2, length($2) - 3)
    nfn += 1
    name[nfn] = fn
    entry[fn] = hex($1)
    next
}
/^ *[0-9a-f]+:\t/ && fn != "" {
    split($0, f, "\t")
    addr = f[1]
    gsub(/[ :]/, "", addr)
    a = hex(addr)
    mnem = f[2]
    ops = f[3]
    if (mnem == ".word") word[a] = ops
    if (mnem == "nop" || mnem ~ /^\./ || mnem == "udf" || mnem == "") next
    # a register loaded from the literal pool ("ldr r4, [pc, #268]  @ (7bc <...>)"), for decrement
    if (mnem ~ /^ldr(\.w)?$/ && match(ops, /^r[0-9]+, \[pc, #[0-9]+\]$/) && match(f[4], /\(([0-9a-f]+) /)) {
        split(ops, reg, ",")
        lit = f[4]
        sub(/^@ \(/, "", lit)
        sub(/ .*/, "", lit)
        literal[fn, reg[1]] = hex(lit)
    }
    d = decrement(mnem, ops)
    if (d > 0) {
        nd[fn] += 1
        d_at[fn, nd[fn]] = a
        d_bytes[fn, nd[fn]] = d
    }
    last_leaves[fn] = leaves(mnem, ops)
    if (mnem ~ /^blx/ && ops ~ /^r[0-9]/) {
        if (indirect_targets == "") indirect[fn] = mnem " " ops
        else for (i = 1; i <= n_targets; ++i) { # entered at its entry, known only at the end
            nc[fn] += 1
            c_at[fn, nc[fn]] = a
            c_fn[fn, nc[fn]] = targets[i]
            c_to[fn, nc[fn]] = -1
        }
    }
    if (mnem ~ /^bl?x?(eq|ne|cs|cc|hs|lo|mi|pl|vs|vc|hi|ls|ge|lt|gt|le|al)?(\.n|\.w)?$/ && mnem !~ /^bx/ &&
        match(ops, /<[^>+]+(\+0x[0-9a-f]+)?>/)) {
        target = substr(ops, RSTART + 1, RLENGTH - 2)
        sub(/\+.*/, "", target)
        if (target != fn || mnem ~ /^bl/) {
            nc[fn] += 1
            c_at[fn, nc[fn]] = a
            c_fn[fn, nc[fn]] = target
            split(ops, t, " ")
            c_to[fn, nc[fn]] = hex(t[1])
        }
    }
}
# Most bytes below the caller's sp when entering fn at address from; chain names the path.
function worst(f, from,    key, i, own, best, w, best_chain, nxt) {
    key = f SUBSEP from
    if (key in memo) return memo[key]
    if (key in active) fail("recursion through " f)
    if (f in indirect) fail(f ": indirect call " indirect[f])
    active[key] = 1
    own = 0
    for (i = 1; i <= nd[f]; ++i) if (d_at[f, i] >= from) own += d_bytes[f, i]
    best = 0
    best_chain = ""
    for (i = 1; i <= nc[f]; ++i) {
        if (c_at[f, i] < from || (c_fn[f, i] == f && c_to[f, i] >= from)) continue
        if (c_to[f, i] < 0) {
            if (!(c_fn[f, i] in entry)) fail("no function " c_fn[f, i] " (an indirect call's target)")
            c_to[f, i] = entry[c_fn[f, i]]
        }
        w = worst(c_fn[f, i], c_to[f, i])
        if (w > best) { best = w; best_chain = memo_chain[c_fn[f, i] SUBSEP c_to[f, i]] }
    }
    if (!last_leaves[f] && (f in next_fn)) {
        nxt = next_fn[f]
        w = worst(nxt, entry[nxt])
        if (w > best) { best = w; best_chain = memo_chain[nxt SUBSEP entry[nxt]] }
    }
    delete active[key]
    memo[key] = own + best
    memo_chain[key] = f (best_chain == "" ? "" : " -> " best_chain)
    return memo[key]
}
END {
    if (failed) exit 1
    for (i = 1; i <= np; ++i) { # the frames sized by a literal word: add sp, -n or sub sp, n
        if (!(p_word[i] in word)) fail(p_fn[i] ": the literal word of an sp adjustment is not in the listing")
        w = word[p_word[i]]
        sub(/^0x/, "", w)
        v = hex(w)
        if (v >= 2147483648) v -= 4294967296
        v *= p_sign[i]
        if (v <= 0) continue # a release, not counted (as pops are not)
        nd[p_fn[i]] += 1
        d_at[p_fn[i], nd[p_fn[i]]] = p_at[i]
        d_bytes[p_fn[i], nd[p_fn[i]]] = v
    }
    for (i = 1; i < nfn; ++i) next_fn[name[i]] = name[i + 1]
    if (!(root in entry)) fail("no function " root)
    b = worst(root, entry[root])
    own = 0
    for (i = 1; i <= nd[root]; ++i) own += d_bytes[root, i]
    print b, own, memo_chain[root SUBSEP entry[root]]
    reach(root)
    line = "reach:"
    for (i = 1; i <= nfn; ++i) if ((name[i] in reached) && !(name[i] in listed)) { line = line " " name[i]; listed[name[i]] = 1 }
    print line
}
# Every function f can enter: its calls and branches, and the next one when it falls through.
function reach(f,    i) {
    if (f in reached) return
    reached[f] = 1
    for (i = 1; i <= nc[f]; ++i) reach(c_fn[f, i])
    if (!last_leaves[f] && (f in next_fn)) reach(next_fn[f])
}
