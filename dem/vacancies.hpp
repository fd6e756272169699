#pragma once
// Vacancies in the FCC array (docs/scenes.md [box], docs/model.md §2): a
// fraction of the lattice sites left empty, chosen by a seeded draw that
// gives the same sites on every platform and compiler, so a run with
// vacancies repeats bit for bit.
//
// The draw: the sites are numbered in the canonical order (layer from the
// base, then row j, then column i; the number of site (i, j, k) is
// k * 2 nx ny + j nx + i / 2); a Fisher-Yates shuffle of those numbers with
// std::mt19937_64 seeded with box.vacancy_seed (a generator whose output
// sequence the C++ standard fixes) and uniform_index below (not
// std::uniform_int_distribution, whose mapping each standard library chooses
// for itself); the vacancies are the first vacancy_count(box) sites of the
// shuffled order that are not kept. The kept sites are the loaded particles
// (load.particles top-layer sites nearest the axis): the load then acts at
// the same point for every seed and fraction, so a sweep over disorder does
// not also move the load off the axis the continuum solutions put it on.
#include <cstdint>
#include <random>
#include <vector>

#include "dem/config.hpp"

namespace cvd::dem {

// A uniform integer in [0, n), n >= 1, from the generator's 64-bit outputs
// by rejection: outputs at or above the largest multiple of n are drawn
// again, so every residue is equally likely and the result depends only on
// the generator's (standard-fixed) sequence.
std::uint64_t uniform_index(std::mt19937_64& generator, std::uint64_t n);

// Empty sites: round(vacancy_fraction x lattice sites), halves up.
long vacancy_count(const BoxParameters& b);

// Of `sites` sites in canonical order, which are vacant (true): `count` of
// them, none of those in `kept` (canonical numbers), drawn as described
// above. Needs count <= sites - kept.size() (the scene parser checks it).
std::vector<bool> draw_vacancies(std::size_t sites, const std::vector<std::size_t>& kept, long count,
                                 std::uint64_t seed);

}  // namespace cvd::dem
