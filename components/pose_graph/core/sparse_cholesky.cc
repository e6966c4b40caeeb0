#include "components/pose_graph/core/sparse_cholesky.h"

#include <suitesparse/cholmod.h>

#include <stdexcept>

namespace ralc::pose_graph {

struct SparseCholesky::Impl {
  cholmod_common common;
  cholmod_factor* factor = nullptr;
  std::vector<int> pattern_p, pattern_i;  // the analysed pattern
  int n = 0;
  bool ok = false;

  Impl() {
    cholmod_start(&common);
    common.print = 0;
    common.error_handler = nullptr;
    common.nmethods = 1;  // AMD only: the graphs here are sparse and nearly planar
    common.method[0].ordering = CHOLMOD_AMD;
    common.postorder = 1;
    common.supernodal = CHOLMOD_AUTO;
  }
  ~Impl() {
    if (factor != nullptr) cholmod_free_factor(&factor, &common);
    cholmod_finish(&common);
  }
};

SparseCholesky::SparseCholesky() : impl_(std::make_unique<Impl>()) {}
SparseCholesky::~SparseCholesky() = default;

bool SparseCholesky::Factorize(int n, const std::vector<Eigen::Triplet<double>>& upper) {
  Impl& m = *impl_;
  m.ok = false;
  cholmod_triplet* t = cholmod_allocate_triplet(n, n, upper.size(), /*stype upper*/ 1, CHOLMOD_REAL, &m.common);
  if (t == nullptr) throw std::bad_alloc();
  auto* ti = static_cast<int*>(t->i);
  auto* tj = static_cast<int*>(t->j);
  auto* tx = static_cast<double*>(t->x);
  std::size_t k = 0;
  for (const auto& e : upper) {
    if (e.row() > e.col()) continue;
    ti[k] = e.row();
    tj[k] = e.col();
    tx[k] = e.value();
    ++k;
  }
  t->nnz = k;
  cholmod_sparse* a = cholmod_triplet_to_sparse(t, k, &m.common);
  cholmod_free_triplet(&t, &m.common);
  if (a == nullptr) throw std::bad_alloc();
  const auto* ap = static_cast<const int*>(a->p);
  const auto* ai = static_cast<const int*>(a->i);
  const int nnz = ap[n];
  const bool same = m.factor != nullptr && m.n == n && static_cast<int>(m.pattern_i.size()) == nnz &&
                    std::equal(ap, ap + n + 1, m.pattern_p.begin()) && std::equal(ai, ai + nnz, m.pattern_i.begin());
  if (!same) {
    if (m.factor != nullptr) cholmod_free_factor(&m.factor, &m.common);
    m.factor = cholmod_analyze(a, &m.common);
    ++analyses_;
    m.n = n;
    m.pattern_p.assign(ap, ap + n + 1);
    m.pattern_i.assign(ai, ai + nnz);
  }
  const int status = m.factor != nullptr ? cholmod_factorize(a, m.factor, &m.common) : 0;
  cholmod_free_sparse(&a, &m.common);
  m.ok = m.factor != nullptr && status != 0 && m.common.status == CHOLMOD_OK &&
         m.factor->minor == static_cast<std::size_t>(n);
  return m.ok;
}

Eigen::MatrixXd SparseCholesky::Solve(const Eigen::MatrixXd& b) const {
  Impl& m = *impl_;
  if (!m.ok) throw std::logic_error("SparseCholesky::Solve without a successful factorization");
  if (b.rows() != m.n) throw std::invalid_argument("SparseCholesky::Solve: size mismatch");
  cholmod_dense rhs;
  rhs.nrow = m.n;
  rhs.ncol = b.cols();
  rhs.nzmax = m.n * b.cols();
  rhs.d = m.n;
  rhs.x = const_cast<double*>(b.data());
  rhs.z = nullptr;
  rhs.xtype = CHOLMOD_REAL;
  rhs.dtype = CHOLMOD_DOUBLE;
  cholmod_dense* x = cholmod_solve(CHOLMOD_A, m.factor, &rhs, &m.common);
  if (x == nullptr) throw std::runtime_error("cholmod_solve failed");
  Eigen::MatrixXd out = Eigen::Map<const Eigen::MatrixXd>(static_cast<const double*>(x->x), m.n, b.cols());
  cholmod_free_dense(&x, &m.common);
  return out;
}

}  // namespace ralc::pose_graph
