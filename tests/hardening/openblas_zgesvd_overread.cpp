// Reproducer of a third-party bug found by the sanitizer build (issue #8); not part of any test
// target (only tests/<dir>/*_test.cpp are built). OpenBLAS 0.3.21 (Debian 12), AVX kernels:
// LAPACKE_zgesvd('N', 'N') on an n × (n+m) column-major matrix with lda = n reads past the end of
// the matrix (zgesvd → zgebrd/zgelqf → zlarf → zgemv_n_{SANDYBRIDGE,HASWELL,SKYLAKEX,COOPERLAKE}).
// The matrix is placed so that it ends PAD bytes before a PROT_NONE page; each size whose call
// touches that page is printed. analysis::PbhSmallestSingularValue makes exactly this call, so under
// ASan (whose allocator may end a block at an unmapped page) test_analysis died with SEGV in
// zgemv_n; in Release the over-read usually lands in mapped heap memory and goes unnoticed.
// PbhSmallestSingularValue now passes a buffer with spare entries after the matrix.
//
//   g++ -O1 tests/hardening/openblas_zgesvd_overread.cpp -llapacke -o /tmp/overread
//   /tmp/overread                          # "56 of 64 sizes read past the end of A" (n, m ≤ 16, 4)
//   OPENBLAS_CORETYPE=Nehalem /tmp/overread  # "0 of 64 ..." (the SSE kernels do not over-read)
//   PAD=4096 NMAX=120 /tmp/overread       # 0: the over-read stays below 4 KB up to n = 120
// LAPACKE_dgesvd (real) does not over-read at these sizes.
#include <lapacke.h>
#include <sys/mman.h>
#include <unistd.h>

#include <complex>
#include <csetjmp>
#include <csignal>
#include <cstdio>
#include <cstdlib>

static sigjmp_buf jump;
static void OnSegv(int) { siglongjmp(jump, 1); }

int main() {
  const long page = sysconf(_SC_PAGESIZE);
  const long pad = std::getenv("PAD") ? std::atol(std::getenv("PAD")) : 0;
  const int n_max = std::getenv("NMAX") ? std::atoi(std::getenv("NMAX")) : 16;
  int bad = 0, total = 0;
  for (int n = 1; n <= n_max; ++n) {
    for (int m = 1; m <= 4; ++m) {
      const size_t bytes = sizeof(std::complex<double>) * n * (n + m) + pad;
      const size_t span = (bytes + page - 1) / page * page;
      char* base = static_cast<char*>(
          mmap(nullptr, span + page, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0));
      mprotect(base + span, page, PROT_NONE);
      auto* a = reinterpret_cast<std::complex<double>*>(base + span - bytes);
      for (int k = 0; k < n * (n + m); ++k) a[k] = std::complex<double>(1.0 / (k + 1), 0.5 * k);
      static double s[1024], superb[1024];
      std::complex<double> unused = 0;
      ++total;
      std::signal(SIGSEGV, OnSegv);
      if (sigsetjmp(jump, 1) == 0) {
        LAPACKE_zgesvd(LAPACK_COL_MAJOR, 'N', 'N', n, n + m,
                       reinterpret_cast<lapack_complex_double*>(a), n, s,
                       reinterpret_cast<lapack_complex_double*>(&unused), 1,
                       reinterpret_cast<lapack_complex_double*>(&unused), 1, superb);
      } else {
        ++bad;
        std::printf("read past the matrix: n = %d, m = %d\n", n, m);
      }
      munmap(base, span + page);
    }
  }
  std::printf("%d of %d sizes read past the end of A\n", bad, total);
  return bad == 0 ? 0 : 1;
}
