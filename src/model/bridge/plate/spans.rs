//! Decks made of several spans along x: the O(1) span lookup both kinds
//! share ([`SpanIndex`]), and the deck of *independent* simply supported
//! spans laid end to end ([`SimpleSpans`], the Senneterre layout of the seed
//! paper), as opposed to one plate continuous over its piers
//! ([`PlateModel::continuous`]).
//!
//! Independent spans share no dof: the free dofs are the spans' own, span
//! after span (span k's dof d is `offset_k + d`), K_b and M_b are
//! block-diagonal, and so the modes of the whole deck are the spans' own
//! modes, each zero outside its span, merged and sorted by frequency.

use faer::Mat;

use super::{PlateError, PlateInfluence, PlateModel};
use crate::model::bridge::beam::Triplet;
use crate::model::deck::{Deck, LineSegment, ShapeSample};
use crate::model::modal::ModalBasis;

/// Which span holds x, in O(1): a table of equal buckets no wider than the
/// shortest span, so a bucket meets at most two spans and one comparison
/// decides. A point on a pier belongs to the span on its left.
#[derive(Clone, Debug, PartialEq)]
pub struct SpanIndex {
    /// Span boundaries x_0 = 0 < x_1 < … < x_s = L \[m\].
    bounds: Vec<f64>,
    /// Bucket width \[m\] (the shortest span).
    bucket: f64,
    /// Per bucket b: the span holding x = b · bucket (lower one at a pier).
    first: Vec<usize>,
}

impl SpanIndex {
    /// The index of spans of `lengths` \[m\] (each finite and > 0, checked
    /// by the caller), laid end to end from x = 0.
    pub fn new(lengths: &[f64]) -> Self {
        let mut bounds = Vec::with_capacity(lengths.len() + 1);
        bounds.push(0.0);
        for l in lengths {
            let last = bounds[bounds.len() - 1];
            bounds.push(last + l);
        }
        let total = bounds[bounds.len() - 1];
        let bucket = lengths.iter().copied().fold(f64::INFINITY, f64::min);
        let count = ((total / bucket).ceil() as usize).max(1);
        let mut first = Vec::with_capacity(count);
        let mut s = 0;
        for b in 0..count {
            let x = b as f64 * bucket;
            while s + 1 < lengths.len() && x > bounds[s + 1] {
                s += 1;
            }
            first.push(s);
        }
        Self {
            bounds,
            bucket,
            first,
        }
    }

    /// Number of spans.
    pub fn len(&self) -> usize {
        self.bounds.len() - 1
    }

    /// Whether there are no spans (never, for a built index).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// x where span `k` starts \[m\].
    pub fn start(&self, k: usize) -> f64 {
        self.bounds[k]
    }

    /// Total length L \[m\].
    pub fn total(&self) -> f64 {
        self.bounds[self.bounds.len() - 1]
    }

    /// The span holding x \[m\] (on a pier: the left one); `None` off
    /// [0, L] or for NaN. O(1), allocates nothing.
    pub fn find(&self, x: f64) -> Option<usize> {
        if !(0.0..=self.total()).contains(&x) {
            return None;
        }
        if self.len() == 1 {
            // One span: nothing to search (the probe asks for every contact
            // on every step).
            return Some(0);
        }
        let b = ((x / self.bucket) as usize).min(self.first.len() - 1);
        let mut s = self.first[b];
        // At most one step either way (a bucket is no wider than a span;
        // back only when rounding of x / bucket or b · bucket puts x on the
        // pier that starts span s); the bounds keep rounding from walking off.
        while s + 1 < self.len() && x > self.bounds[s + 1] {
            s += 1;
        }
        while s > 0 && x <= self.bounds[s] {
            s -= 1;
        }
        Some(s)
    }
}

/// A deck of independent simply supported plate spans end to end (module
/// docs). Built from one [`PlateModel`] per span, each in its own
/// coordinates x ∈ [0, l_k]; this deck places span k at x_k = l_1 + … + l_{k−1}.
#[derive(Clone, Debug)]
pub struct SimpleSpans {
    spans: Vec<PlateModel>,
    index: SpanIndex,
    /// First free dof of each span, and the total at the end.
    offsets: Vec<usize>,
}

impl SimpleSpans {
    /// The deck of `spans`, left to right; they must share one width.
    pub fn new(spans: Vec<PlateModel>) -> Result<Self, PlateError> {
        let Some(first) = spans.first() else {
            return Err(PlateError::SpanMesh {
                spans: 0,
                meshes: 0,
            });
        };
        let width = first.width();
        if let Some(other) = spans.iter().find(|s| s.width() != width) {
            return Err(PlateError::SpanWidths {
                first: width,
                other: other.width(),
            });
        }
        let lengths: Vec<f64> = spans.iter().map(PlateModel::length).collect();
        let mut offsets = Vec::with_capacity(spans.len() + 1);
        let mut n = 0;
        for s in &spans {
            offsets.push(n);
            n += s.free_dof_count();
        }
        offsets.push(n);
        Ok(Self {
            index: SpanIndex::new(&lengths),
            spans,
            offsets,
        })
    }

    /// The spans, left to right, each in its own coordinates.
    pub fn spans(&self) -> &[PlateModel] {
        &self.spans
    }

    /// The span lookup along x.
    pub fn span_index(&self) -> &SpanIndex {
        &self.index
    }

    /// First free dof of span `k` in the deck's numbering.
    pub fn dof_offset(&self, k: usize) -> usize {
        self.offsets[k]
    }

    /// Total free dofs N = Σ N_k.
    pub fn free_dof_count(&self) -> usize {
        self.offsets[self.offsets.len() - 1]
    }

    /// Total length L = Σ l_k \[m\].
    pub fn length(&self) -> f64 {
        self.index.total()
    }

    /// Deck width b \[m\].
    pub fn width(&self) -> f64 {
        self.spans[0].width()
    }

    /// The span holding x and the point in its coordinates (x − x_k).
    fn local(&self, x: f64) -> Option<(usize, f64)> {
        let k = self.index.find(x)?;
        // Clamped so rounding of x − x_k cannot leave the span.
        Some((
            k,
            (x - self.index.start(k)).clamp(0.0, self.spans[k].length()),
        ))
    }

    /// Fills `out` at (x, y) \[m\] from the span there (its dofs shifted to
    /// the deck's numbering); `false` off the deck. Allocates nothing.
    pub fn shape_at_into(&self, x: f64, y: f64, out: &mut ShapeSample) -> bool {
        out.clear();
        let Some((k, xl)) = self.local(x) else {
            return false;
        };
        if !self.spans[k].shape_at_into(xl, y, out) {
            return false;
        }
        let off = self.offsets[k];
        for d in &mut out.dof[..out.len] {
            *d += off;
        }
        true
    }

    /// The [`LineSegment`] at (x, y) \[m\] from the span there (x0 and dofs
    /// in the deck's frame and numbering); `false` off the deck.
    pub fn line_segment_into(&self, x: f64, y: f64, out: &mut LineSegment) -> bool {
        out.len = 0;
        let Some((k, xl)) = self.local(x) else {
            return false;
        };
        if !self.spans[k].line_segment_into(xl, y, out) {
            return false;
        }
        out.x0 += self.index.start(k);
        let off = self.offsets[k];
        for d in &mut out.dof[..out.len] {
            *d += off;
        }
        true
    }

    /// The lowest `r` modes of the deck: each span's lowest min(r, N_k)
    /// modes (dense, [`PlateModel::modes`]), merged and sorted by frequency
    /// (ties in span order), each mode zero outside its span. Mass-normalised
    /// because each span's is and the blocks do not overlap.
    pub fn modes(&self, r: usize) -> Result<ModalBasis, PlateError> {
        let n = self.free_dof_count();
        let r = r.min(n);
        let mut per_span = Vec::with_capacity(self.spans.len());
        let mut all = Vec::new();
        for (k, s) in self.spans.iter().enumerate() {
            let basis = s.modes(r.min(s.free_dof_count()))?;
            for (j, w) in basis.omega().iter().enumerate() {
                all.push((*w, k, j));
            }
            per_span.push(basis);
        }
        // Stable sort: equal frequencies (identical spans) keep span order.
        all.sort_by(|a, b| a.0.total_cmp(&b.0));
        all.truncate(r);
        let mut phi = Mat::<f64>::zeros(n, all.len());
        for (col, &(_, k, j)) in all.iter().enumerate() {
            let basis = &per_span[k];
            for d in 0..self.spans[k].free_dof_count() {
                phi[(self.offsets[k] + d, col)] = basis.phi_row(d)[j];
            }
        }
        let omega = all.iter().map(|m| m.0).collect();
        Ok(ModalBasis::from_mass_normalised(omega, phi.as_ref())?)
    }

    /// K_b and M_b of the whole deck as triplets: the spans' own, dofs
    /// shifted (block-diagonal).
    pub fn stiffness_and_mass_triplets(&self) -> (Vec<Triplet>, Vec<Triplet>) {
        let (mut k, mut m) = (Vec::new(), Vec::new());
        for (s, &off) in self.spans.iter().zip(&self.offsets) {
            let (ks, ms) = s.stiffness_and_mass_triplets();
            k.extend(ks.into_iter().map(|(i, j, v)| (i + off, j + off, v)));
            m.extend(ms.into_iter().map(|(i, j, v)| (i + off, j + off, v)));
        }
        (k, m)
    }

    /// The static influence surface of the deflection at (x, y) \[m\]: that
    /// of the span holding the probe; loads on other spans do not reach it.
    pub fn static_influence(&self, x: f64, y: f64) -> Result<SimpleSpansInfluence, PlateError> {
        let off_deck = PlateError::ProbeOffDeck {
            x,
            y,
            length: self.length(),
            half_width: 0.5 * self.width(),
        };
        let Some((k, xl)) = self.local(x) else {
            return Err(off_deck);
        };
        let influence = self.spans[k].static_influence(xl, y).map_err(|e| match e {
            PlateError::ProbeOffDeck { .. } => off_deck,
            other => other,
        })?;
        Ok(SimpleSpansInfluence { span: k, influence })
    }
}

impl Deck for SimpleSpans {
    fn shape_at_into(&self, x: f64, y: f64, out: &mut ShapeSample) -> bool {
        SimpleSpans::shape_at_into(self, x, y, out)
    }
    fn line_segment_into(&self, x: f64, y: f64, out: &mut LineSegment) -> Option<bool> {
        Some(SimpleSpans::line_segment_into(self, x, y, out))
    }
    fn x_range(&self) -> (f64, f64) {
        (0.0, self.length())
    }
    fn y_range(&self) -> Option<(f64, f64)> {
        Some((-0.5 * self.width(), 0.5 * self.width()))
    }
}

/// The static influence surface of one probe point on a [`SimpleSpans`]
/// deck, from [`SimpleSpans::static_influence`].
#[derive(Clone, Debug)]
pub struct SimpleSpansInfluence {
    span: usize,
    influence: PlateInfluence,
}

impl SimpleSpansInfluence {
    /// Deflection at the probe [m, up positive] under a unit downward force
    /// at (x, y) \[m\]; zero off the probe's span. `deck` must be the deck
    /// this surface was computed from. Allocates nothing.
    pub fn deflection_at(&self, deck: &SimpleSpans, x: f64, y: f64) -> f64 {
        match deck.local(x) {
            Some((k, xl)) if k == self.span => self.influence.deflection_at(&deck.spans[k], xl, y),
            // A load on the pier itself belongs to the left span; a pier
            // carries it directly, so it deflects nothing either way.
            _ => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reference: a linear scan, left span at a pier.
    fn scan(bounds: &[f64], x: f64) -> Option<usize> {
        if !(bounds[0]..=bounds[bounds.len() - 1]).contains(&x) {
            return None;
        }
        (0..bounds.len() - 1).find(|&s| x <= bounds[s + 1])
    }

    #[test]
    fn the_bucket_lookup_equals_a_linear_scan() {
        for lengths in [
            vec![25.0, 32.0, 25.0],
            vec![1.0, 50.0, 0.5, 10.0],
            vec![7.3],
            vec![0.1, 0.1, 30.0, 0.1],
        ] {
            let index = SpanIndex::new(&lengths);
            let bounds = index.bounds.clone();
            let total = index.total();
            // Every pier exactly, both sides of it, and a fine sweep.
            let mut xs: Vec<f64> = bounds.clone();
            for b in &bounds {
                xs.extend([b - 1e-9, b + 1e-9]);
            }
            xs.extend((0..=5000).map(|i| total * i as f64 / 5000.0));
            xs.extend([-1e-12, total + 1e-12, f64::NAN, f64::INFINITY]);
            for x in xs {
                assert_eq!(index.find(x), scan(&bounds, x), "{lengths:?} at x = {x}");
            }
        }
    }
}
