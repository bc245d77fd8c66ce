// How far apart the cores of a two-thread team are: the one-way time of a
// cache line between threads 0 and 1, which every line one thread writes and
// the other reads in a step pays (the interface particles' positions and
// velocities, the shared particles' partial sums). On a VM it can change by
// ten times from one minute to the next, and a two-thread step with it:
// `dem bench` prints it so that each two-thread figure says which it had.
#pragma once

namespace qs {

// Median over `rounds` of each round's mean one-way time (ns) while threads
// 0 and 1 pass a flag back and forth; NaN when a team would have fewer than
// two threads. Bounded in time (each round stops after ~2 ms), so it also
// returns when both threads share one CPU.
double core_to_core_ns(int rounds = 5);

}  // namespace qs
