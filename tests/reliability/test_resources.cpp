// Resource guards (tomodem/resources.hpp): a step that would need more memory
// than is available is refused with a ResourceLimit naming the need, what is
// available and the option that makes it fit; absurd sizes never overflow.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "tomodem/error.hpp"
#include "tomodem/resources.hpp"

namespace {

using tomodem::available_memory_bytes;
using tomodem::check_memory;
using tomodem::checked_product;
using tomodem::format_bytes;

// Sets TOMODEM_MEMORY_LIMIT_MB for one test and restores it.
struct MemoryLimitEnv {
    explicit MemoryLimitEnv(const char* mb) { ::setenv("TOMODEM_MEMORY_LIMIT_MB", mb, 1); }
    ~MemoryLimitEnv() { ::unsetenv("TOMODEM_MEMORY_LIMIT_MB"); }
};

TEST(Resources, AvailableMemoryIsPositiveAndBelowPhysicalMemory) {
    const std::uint64_t avail = available_memory_bytes();
    const std::uint64_t physical =
        static_cast<std::uint64_t>(::sysconf(_SC_PHYS_PAGES)) * static_cast<std::uint64_t>(::sysconf(_SC_PAGESIZE));
    EXPECT_GT(avail, 0u);
    EXPECT_LE(avail, physical);
}

TEST(Resources, EnvironmentLimitCapsAvailableMemory) {
    MemoryLimitEnv env("100");
    EXPECT_EQ(available_memory_bytes(), 100u * 1024u * 1024u);
}

TEST(Resources, MalformedEnvironmentLimitIsInvalidInputNamingIt) {
    MemoryLimitEnv env("lots");
    try {
        (void)available_memory_bytes();
        FAIL() << "no exception";
    } catch (const tomodem::InvalidInput& e) {
        EXPECT_NE(std::string(e.what()).find("TOMODEM_MEMORY_LIMIT_MB: 'lots'"), std::string::npos) << e.what();
    }
}

TEST(Resources, CheckMemoryPassesWhatFits) {
    MemoryLimitEnv env("100");
    EXPECT_NO_THROW(check_memory(99u * 1024u * 1024u, "segment: distance map", "--downsample 2"));
}

TEST(Resources, CheckMemoryRefusesWithNeedAvailableAndOption) {
    MemoryLimitEnv env("1000");  // 1048.6 MB = 1.0 GB
    try {
        check_memory(std::uint64_t{5'100'000'000}, "segment: distance map of tomogram.tif",
                     "--downsample 2 needs 1/8 of it");
        FAIL() << "no exception";
    } catch (const tomodem::ResourceLimit& e) {
        EXPECT_STREQ(e.what(),
                     "segment: distance map of tomogram.tif needs 5.1 GB, 1.0 GB available; "
                     "--downsample 2 needs 1/8 of it");
    }
}

TEST(Resources, RlimitAsIsHonoured) {
#if defined(__SANITIZE_ADDRESS__)
    // AddressSanitizer maps terabytes of shadow memory, so any RLIMIT_AS
    // small enough to test makes its own mmap fail: the Release run tests this.
    GTEST_SKIP() << "RLIMIT_AS cannot be lowered under AddressSanitizer";
#endif
    // In a child, so the limit does not constrain the rest of the test binary.
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
        rlimit rl{};
        ::getrlimit(RLIMIT_AS, &rl);
        rl.rlim_cur = std::uint64_t{4} << 30;  // 4 GiB of address space
        if (::setrlimit(RLIMIT_AS, &rl) != 0) ::_exit(3);
        const std::uint64_t avail = available_memory_bytes();
        ::_exit(avail <= (std::uint64_t{4} << 30) ? 0 : 1);
    }
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0) << "available_memory_bytes ignores RLIMIT_AS (3: setrlimit failed)";
}

TEST(Resources, CheckedProductOfAbsurdDimensionsIsResourceLimit) {
    EXPECT_EQ(checked_product({1600, 1600, 2000, 4}, "distance map"), std::uint64_t{20'480'000'000});
    EXPECT_EQ(checked_product({0, UINT64_MAX, UINT64_MAX}, "empty"), 0u);
    try {
        (void)checked_product({4294967295u, 4294967295u, 65535u}, "huge.tif: 4294967295x4294967295x65535 voxels");
        FAIL() << "no exception";
    } catch (const tomodem::ResourceLimit& e) {
        EXPECT_NE(std::string(e.what()).find("huge.tif"), std::string::npos);
        EXPECT_NE(std::string(e.what()).find("overflows"), std::string::npos);
    }
}

TEST(Resources, FormatBytesReadsAsAPersonWouldSayIt) {
    EXPECT_EQ(format_bytes(512), "512 B");
    EXPECT_EQ(format_bytes(12'300), "12 kB");
    EXPECT_EQ(format_bytes(312'400'000), "312 MB");
    EXPECT_EQ(format_bytes(5'120'000'000), "5.1 GB");
    EXPECT_EQ(format_bytes(3'000'000'000'000), "3.0 TB");
}

}  // namespace
