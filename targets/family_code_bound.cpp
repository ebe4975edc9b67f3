// family_code_bound MEMBERS: prints family_code_bound(MEMBERS), the bytes the generator keeps for
// a family's own code and tables (generator/family/family.hpp), which run_firmware.sh holds the
// family object to.
#include "family/family.hpp"

#include <cstdio>
#include <cstdlib>

int main(int argc, char** argv) {
    char* end = nullptr;
    const long n = argc == 2 ? std::strtol(argv[1], &end, 10) : 0;
    if (argc != 2 || *end != '\0' || n < 1) {
        std::fprintf(stderr, "usage: %s MEMBERS\n", argv[0]);
        return 1;
    }
    std::printf("%zu\n", empcc::family_code_bound(static_cast<std::size_t>(n)));
    return 0;
}
