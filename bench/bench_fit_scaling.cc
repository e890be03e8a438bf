// Where the learner saturates with many robots (docs/learner.md, "Several robots"): the fit after
// each iteration is the one serial step, and it grows with the tasks, since π and π_exp are fitted
// to every training task's elites. This times one CVAE fit (the learner fits two an iteration) at
// the shipped settings (200 epochs, batch 32, 3,072-d conditions, 13-d residuals) on the elites of
// 1, 10 and 100 tasks (10 elites each), on random rows of the learner's shapes, one intra-op
// thread as the learner runs it. Run: build/bench/bench_fit_scaling [max_tasks]

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "whirl/learner/policy.h"

int main(int argc, char** argv) {
  using whirl::learner::CvaeOptions;
  using whirl::learner::CvaePolicy;
  const int max_tasks = argc > 1 ? std::atoi(argv[1]) : 100;
  const float scale = argc > 2 ? static_cast<float>(std::atof(argv[2])) : 1.0f / 55.4f;
  if (max_tasks < 1) {
    std::fprintf(stderr, "usage: bench_fit_scaling [max_tasks >= 1]\n");
    return 2;
  }
  constexpr int kCondition = 3072, kAction = 13, kElites = 10;
  const CvaeOptions options;
  std::printf("one CVAE fit (%d epochs, batch %d) on 10 elites a task (after one untimed fit):\n", options.epochs,
              options.batch);
  {  // libtorch's first fit in a process pays for its set-up
    CvaePolicy warm(kCondition, kAction, options, 0);
    warm.Fit(Eigen::MatrixXf::Zero(kElites, kCondition), Eigen::MatrixXf::Zero(kElites, kAction), 0);
  }
  for (int tasks = 1; tasks <= max_tasks; tasks *= 10) {
    const int n = tasks * kElites;
    std::mt19937_64 rng(static_cast<std::uint64_t>(tasks));
    std::normal_distribution<float> N(0.0f, 1.0f);
    Eigen::MatrixXf c(n, kCondition), x(n, kAction);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < kCondition; ++j) c(i, j) = N(rng) * scale;
      for (int j = 0; j < kAction; ++j) x(i, j) = 0.2f * N(rng);
    }
    std::vector<double> runs;
    for (int rep = 0; rep < 3; ++rep) {
      CvaePolicy pi(kCondition, kAction, options, 1);
      const auto t0 = std::chrono::steady_clock::now();
      pi.Fit(c, x, 2);
      runs.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    std::printf("  %3d tasks (%4d rows): runs %.2f %.2f %.2f s\n", tasks, n, runs[0], runs[1], runs[2]);
    std::fflush(stdout);
  }
  return 0;
}
