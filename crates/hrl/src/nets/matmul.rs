//! The three matrix products of a dense layer, on row-major `f32` buffers: the forward product
//! `x·w`, the weight gradient `xᵀ·δ` and the input gradient `δ·wᵀ`. Each reads its operands in
//! place with strides (a transpose is the same slice with swapped strides, never a copy). Every
//! product but the smallest goes through nalgebra's strided views to matrixmultiply's kernels, on
//! one thread, in a fixed order: the same inputs give the same bits.

use nalgebra::{Dyn, Matrix, ViewStorage, ViewStorageMut};

/// A read-only view of a matrix in a slice.
type View<'a> = Matrix<f32, Dyn, Dyn, ViewStorage<'a, f32, Dyn, Dyn, Dyn, Dyn>>;
/// A writable view of a matrix in a slice.
type ViewMut<'a> = Matrix<f32, Dyn, Dyn, ViewStorageMut<'a, f32, Dyn, Dyn, Dyn, Dyn>>;

/// Above this size in every dimension nalgebra hands a product to matrixmultiply (its own
/// threshold); at or below it the product is computed here, because nalgebra's own loop
/// assumes contiguous columns and must not see a strided view.
const SMALL_DIM: usize = 5;

/// The fewest rows whose products go to matrixmultiply's kernel.
pub const SMALLEST_KERNEL_ROWS: usize = SMALL_DIM + 1;

/// An operand: a slice and the strides of its rows and columns (element (i, j) is at
/// `i·row_stride + j·col_stride`).
#[derive(Clone, Copy)]
struct Operand<'a> {
    data: &'a [f32],
    rows: usize,
    cols: usize,
    row_stride: usize,
    col_stride: usize,
}

impl<'a> Operand<'a> {
    /// `data` as a `rows × cols` row-major matrix.
    fn rows_of(data: &'a [f32], rows: usize, cols: usize) -> Self {
        Self {
            data: &data[..rows * cols],
            rows,
            cols,
            row_stride: cols,
            col_stride: 1,
        }
    }

    /// The transpose (`cols × rows`) of `data` read as a `rows × cols` row-major matrix.
    fn transpose_of(data: &'a [f32], rows: usize, cols: usize) -> Self {
        Self {
            data: &data[..rows * cols],
            rows: cols,
            cols: rows,
            row_stride: 1,
            col_stride: cols,
        }
    }

    /// The transpose, the same slice with the strides swapped.
    fn transposed(self) -> Self {
        Self {
            rows: self.cols,
            cols: self.rows,
            row_stride: self.col_stride,
            col_stride: self.row_stride,
            ..self
        }
    }

    /// Element (i, j).
    fn at(&self, i: usize, j: usize) -> f32 {
        self.data[i * self.row_stride + j * self.col_stride]
    }

    fn view(&self) -> View<'a> {
        View::from_slice_with_strides_generic(
            self.data,
            Dyn(self.rows),
            Dyn(self.cols),
            Dyn(self.row_stride),
            Dyn(self.col_stride),
        )
    }
}

/// `c = a·b` into the row-major `c` (`a.rows × b.cols`), overwritten.
fn product(c: &mut [f32], a: Operand<'_>, b: Operand<'_>) {
    let (m, k, n) = (a.rows, a.cols, b.cols);
    debug_assert_eq!(k, b.rows);
    let c = &mut c[..m * n];
    if m > SMALL_DIM && n > SMALL_DIM && k > SMALL_DIM {
        let mut out = ViewMut::from_slice_with_strides_generic(c, Dyn(m), Dyn(n), Dyn(n), Dyn(1));
        out.gemm(1.0, &a.view(), &b.view(), 0.0);
        return;
    }
    small_product(c, a, b);
}

/// `c = a·b` for the small shapes (an output layer of 1–4 units, a batch of a few rows), as
/// vectorizable row updates or dot products over contiguous slices: a wide `c` row by row
/// (c[i, :] += a[i, p]·b[p, :]), a narrow one by dot products (c[i, j] = a[i, :]·b[:, j]), or, when
/// `a`'s rows are strided, through its transpose (cᵀ[j, :] += b[p, j]·aᵀ[p, :]). An operand that
/// is not laid out as the form needs is copied first (at most the small matrix).
fn small_product(c: &mut [f32], a: Operand<'_>, b: Operand<'_>) {
    let (m, k, n) = (a.rows, a.cols, b.cols);
    if n >= 8 {
        let b_rows = contiguous_rows(b);
        c.fill(0.0);
        for (i, ci) in c.chunks_exact_mut(n).enumerate() {
            for p in 0..k {
                axpy(ci, a.at(i, p), &b_rows[p * n..(p + 1) * n]);
            }
        }
    } else if a.col_stride == 1 {
        let b_cols = contiguous_rows(b.transposed());
        for i in 0..m {
            let ai = &a.data[i * a.row_stride..i * a.row_stride + k];
            for j in 0..n {
                c[i * n + j] = dot(ai, &b_cols[j * k..(j + 1) * k]);
            }
        }
    } else {
        // a's columns are contiguous: cᵀ (n × m) row by row, then transposed into c.
        let at = a.transposed();
        let mut ct = vec![0.0f32; n * m];
        for (j, row) in ct.chunks_exact_mut(m).enumerate() {
            for p in 0..k {
                let start = p * at.row_stride;
                axpy(row, b.at(p, j), &at.data[start..start + m]);
            }
        }
        for i in 0..m {
            for j in 0..n {
                c[i * n + j] = ct[j * m + i];
            }
        }
    }
}

/// `y += alpha·x`.
fn axpy(y: &mut [f32], alpha: f32, x: &[f32]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += alpha * xi;
    }
}

/// `x·y`, summed in eight lanes (so that it vectorizes), then the lanes in order.
fn dot(x: &[f32], y: &[f32]) -> f32 {
    let mut lanes = [0.0f32; 8];
    let (xc, yc) = (x.chunks_exact(8), y.chunks_exact(8));
    let tail: f32 = xc
        .remainder()
        .iter()
        .zip(yc.remainder())
        .map(|(a, b)| a * b)
        .sum();
    for (xs, ys) in xc.zip(yc) {
        for l in 0..8 {
            lanes[l] += xs[l] * ys[l];
        }
    }
    lanes.iter().sum::<f32>() + tail
}

/// The operand's elements row by row, contiguous: borrowed when they already are, else copied.
fn contiguous_rows<'a>(o: Operand<'a>) -> std::borrow::Cow<'a, [f32]> {
    if o.col_stride == 1 && o.row_stride == o.cols {
        return std::borrow::Cow::Borrowed(o.data);
    }
    let mut out = Vec::with_capacity(o.rows * o.cols);
    for i in 0..o.rows {
        out.extend((0..o.cols).map(|j| o.at(i, j)));
    }
    std::borrow::Cow::Owned(out)
}

/// `y = x·w`: `x` is `rows × d_in`, `w` is `d_in × d_out`, `y` (`rows × d_out`) is overwritten.
pub fn forward(y: &mut [f32], x: &[f32], w: &[f32], rows: usize, d_in: usize, d_out: usize) {
    product(
        y,
        Operand::rows_of(x, rows, d_in),
        Operand::rows_of(w, d_in, d_out),
    );
}

/// How many inputs matrixmultiply's f32 kernel sums in one pass (its `kc`, 256 unless the build
/// sets `MATMUL_SGEMM_KC`); a product over more sums them in blocks and adds the blocks' sums.
const KERNEL_DEPTH: usize = 256;

/// Whether [`forward`] of `rows × d_in` into `d_out` goes to matrixmultiply's kernel in a single
/// pass over the inputs. The kernel then sums each output's products one input after the other,
/// from zero, in one accumulator (fused or not), so that a product over the first inputs, plus
/// the later inputs' terms added one by one, gives the full product's bits.
/// `DenseNet::forward_coded` relies on it.
pub fn forward_sums_in_input_order(rows: usize, d_in: usize, d_out: usize) -> bool {
    rows > SMALL_DIM && d_in > SMALL_DIM && d_out > SMALL_DIM && d_in <= KERNEL_DEPTH
}

/// `dw = xᵀ·δ`: `x` is `rows × d_in`, `δ` is `rows × d_out`, `dw` (`d_in × d_out`) is
/// overwritten.
pub fn weight_gradient(
    dw: &mut [f32],
    x: &[f32],
    delta: &[f32],
    rows: usize,
    d_in: usize,
    d_out: usize,
) {
    product(
        dw,
        Operand::transpose_of(x, rows, d_in),
        Operand::rows_of(delta, rows, d_out),
    );
}

/// `dx = δ·wᵀ`: `δ` is `rows × d_out`, `w` is `d_in × d_out`, `dx` (`rows × d_in`) is
/// overwritten.
pub fn input_gradient(
    dx: &mut [f32],
    delta: &[f32],
    w: &[f32],
    rows: usize,
    d_in: usize,
    d_out: usize,
) {
    product(
        dx,
        Operand::rows_of(delta, rows, d_out),
        Operand::transpose_of(w, d_in, d_out),
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The product by definition, for comparison.
    fn naive(a: &[f32], b: &[f32], n: usize, k: usize, m: usize) -> Vec<f32> {
        let mut c = vec![0.0; n * m];
        for i in 0..n {
            for j in 0..m {
                c[i * m + j] = (0..k).map(|p| a[i * k + p] * b[p * m + j]).sum();
            }
        }
        c
    }

    fn transpose(a: &[f32], r: usize, c: usize) -> Vec<f32> {
        (0..c * r).map(|i| a[(i % r) * c + i / r]).collect()
    }

    fn close(a: &[f32], b: &[f32]) {
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() < 1e-4 * (1.0 + y.abs()), "{x} vs {y}");
        }
    }

    // Shapes on both sides of the switch to matrixmultiply (any dimension ≤ 5 stays here).
    #[test]
    fn the_three_products_match_their_definitions() {
        let shapes = [
            (9, 7, 6),
            (3, 8, 4),
            (17, 12, 1),
            (40, 33, 64),
            (1, 28, 64),
            (6, 6, 6),
        ];
        for (rows, d_in, d_out) in shapes {
            let x: Vec<f32> = (0..rows * d_in)
                .map(|i| ((i * 7) % 11) as f32 - 5.0)
                .collect();
            let w: Vec<f32> = (0..d_in * d_out)
                .map(|i| ((i * 3) % 5) as f32 * 0.5)
                .collect();
            let d: Vec<f32> = (0..rows * d_out)
                .map(|i| ((i * 5) % 7) as f32 - 3.0)
                .collect();
            let mut y = vec![f32::NAN; rows * d_out];
            forward(&mut y, &x, &w, rows, d_in, d_out);
            close(&y, &naive(&x, &w, rows, d_in, d_out));
            let mut dw = vec![f32::NAN; d_in * d_out];
            weight_gradient(&mut dw, &x, &d, rows, d_in, d_out);
            close(
                &dw,
                &naive(&transpose(&x, rows, d_in), &d, d_in, rows, d_out),
            );
            let mut dx = vec![f32::NAN; rows * d_in];
            input_gradient(&mut dx, &d, &w, rows, d_in, d_out);
            close(
                &dx,
                &naive(&d, &transpose(&w, d_in, d_out), rows, d_out, d_in),
            );
        }
    }
}
