// Draws from the caller's numpy.random.Generator, through numpy's BitGenerator C interface.
//
// The core never seeds or owns a generator: it takes the bitgen_t of the caller's Generator
// (its bit_generator.capsule) and advances that one state, so a seed gives one stream across
// Python and the core. The two draws the kernels make are numpy's own algorithms:
// Generator.random() is next_double, and Generator.integers(0, k) for int64 is numpy's bounded
// draw (Lemire's rejection on 32 bits when k - 1 fits, on 64 bits otherwise; nothing drawn
// when k is 1), as in numpy/random/src/distributions/distributions.c.
#pragma once

#include <cstdint>

namespace uavplan {

// numpy/random/bitgen.h: a stable layout numpy documents for C extensions.
struct BitGenerator {
    void* state;
    uint64_t (*next_uint64)(void* state);
    uint32_t (*next_uint32)(void* state);
    double (*next_double)(void* state);
    uint64_t (*next_raw)(void* state);
};

class Random {
  public:
    explicit Random(BitGenerator* generator) : generator_(generator) {}

    // Generator.random(): uniform in [0, 1).
    double random() { return generator_->next_double(generator_->state); }

    // Generator.integers(0, k) for k >= 1.
    int64_t below(int64_t k) {
        const uint64_t range = static_cast<uint64_t>(k) - 1;
        if (range == 0) return 0;
        if (range <= 0xFFFFFFFFULL) {
            if (range == 0xFFFFFFFFULL) return generator_->next_uint32(generator_->state);
            return static_cast<int64_t>(lemire32(static_cast<uint32_t>(range)));
        }
        if (range == 0xFFFFFFFFFFFFFFFFULL) return static_cast<int64_t>(generator_->next_uint64(generator_->state));
        return static_cast<int64_t>(lemire64(range));
    }

  private:
    uint32_t lemire32(uint32_t range) {
        const uint32_t excluded = range + 1;
        uint64_t m = static_cast<uint64_t>(generator_->next_uint32(generator_->state)) * excluded;
        uint32_t leftover = static_cast<uint32_t>(m & 0xFFFFFFFFULL);
        if (leftover < excluded) {
            const uint32_t threshold = (UINT32_MAX - range) % excluded;
            while (leftover < threshold) {
                m = static_cast<uint64_t>(generator_->next_uint32(generator_->state)) * excluded;
                leftover = static_cast<uint32_t>(m & 0xFFFFFFFFULL);
            }
        }
        return static_cast<uint32_t>(m >> 32);
    }

    uint64_t lemire64(uint64_t range) {
        const uint64_t excluded = range + 1;
        unsigned __int128 m = static_cast<unsigned __int128>(generator_->next_uint64(generator_->state)) * excluded;
        uint64_t leftover = static_cast<uint64_t>(m);
        if (leftover < excluded) {
            const uint64_t threshold = (UINT64_MAX - range) % excluded;
            while (leftover < threshold) {
                m = static_cast<unsigned __int128>(generator_->next_uint64(generator_->state)) * excluded;
                leftover = static_cast<uint64_t>(m);
            }
        }
        return static_cast<uint64_t>(m >> 64);
    }

    BitGenerator* generator_;
};

}  // namespace uavplan
