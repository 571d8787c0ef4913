// bench/pagmo_zdt.cpp - pagmo2's NSGA-II on one ZDT problem and seed, scored
// with qccore's indicators, for bench/optimizers.sh --pagmo.
//
//   pagmo_zdt zdtN SEED   ->   "zdtN SEED HV IGD" on one line
//
// Population 100 and 249 generations: pagmo's nsga2 evaluates 100 children
// per generation, so with the initial 100 that is 25,000 evaluations, the
// budget qcar's runs get (robust.budget 25000 = 250 populations of 100).
// Deb's settings: crossover probability 0.9, eta_c 20, mutation probability
// 1/n, eta_m 20. Dimensions are pagmo's and qcar's standard ones (30 for
// ZDT1-3, 10 for ZDT4 and ZDT6). HV: raw objectives of the first
// non-dominated front, reference (1, 1), qc_pareto_hypervolume; IGD:
// qc_pareto_igd against qc_zdt_front's 1000 points. pagmo's seeds are its own
// (its generator is not qcar's), so only the distributions compare.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/nsga2.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/problems/zdt.hpp>
#include <pagmo/utils/multi_objective.hpp>

extern "C" {
#include "pareto.h"
#include "zdt.h"
}

int main(int argc, char **argv)
{
    if (argc != 3 || std::strncmp(argv[1], "zdt", 3) != 0) {
        std::fprintf(stderr, "usage: pagmo_zdt zdtN SEED\n");
        return 2;
    }
    const unsigned id = (unsigned)std::atoi(argv[1] + 3);
    const unsigned seed = (unsigned)std::strtoul(argv[2], nullptr, 10);
    const unsigned dim = id <= 3 ? 30u : 10u;
    if (id < 1 || id > 6 || id == 5) {
        std::fprintf(stderr, "pagmo_zdt: zdt1, 2, 3, 4 or 6\n");
        return 2;
    }
    pagmo::problem prob{pagmo::zdt(id, dim)};
    pagmo::population pop{prob, 100u, seed};
    pagmo::algorithm algo{pagmo::nsga2(249u, 0.9, 20., 1.0 / dim, 20., seed)};
    pop = algo.evolve(pop);

    const auto &fs = pop.get_f();
    auto front = pagmo::non_dominated_front_2d(fs);
    std::vector<double> f;
    for (auto i : front) {
        f.push_back(fs[i][0]);
        f.push_back(fs[i][1]);
    }
    const double ref[2] = {1.0, 1.0};
    std::vector<double> tf(2000);
    qc_zdt_front((qc_problem)id, 1000, tf.data());
    double hv = qc_pareto_hypervolume(f.data(), front.size(), ref);
    double igd = qc_pareto_igd(f.data(), front.size(), tf.data(), 1000);
    std::printf("%s %u %.17g %.17g\n", argv[1], seed, hv, igd);
    return 0;
}
