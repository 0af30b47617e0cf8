// Forward-mode symbolic differentiation over the expression graph.
// A Differentiator owns one memo (old handle -> derivative handle) for one
// variable; derivatives are interned into the same graph, so they share nodes
// with the function and with each other (no expression swell on a DAG).
// The walk is iterative in handle order (operands precede users), never
// recursive, so deep graphs cannot overflow the stack.
#pragma once

#include "graph.hpp"

#include <vector>

namespace shapes::ir {

class Differentiator {
  public:
    Differentiator(Graph& graph, int var) : g_(graph), var_(var) {}
    // d f / d u_var. Memoized: calling again for any node already reached is O(1).
    NodeId d(NodeId f);

  private:
    NodeId rule(NodeId n);
    Graph& g_;
    int var_;
    std::vector<NodeId> memo_; // indexed by handle; kNoNode = not yet computed
};

// Nodes reachable from `roots` (a DAG count), as a mask over the arena.
std::vector<char> reachable(const Graph& g, const std::vector<NodeId>& roots);
size_t dag_size(const Graph& g, const std::vector<NodeId>& roots);
// The number of nodes the same expressions would have as unshared trees
// (what a naive recursive derivative would build). A double, since it grows
// exponentially on shared DAGs.
double tree_size(const Graph& g, const std::vector<NodeId>& roots);

} // namespace shapes::ir
