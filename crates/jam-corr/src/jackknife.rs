//! Leave-one-block-out pooling for jackknife errors, by merging only.

use crate::error::Result;

/// For blocks `B_0..B_{n-1}`, entry `b` of the result is the merge of every
/// block but `B_b`, built from prefix and suffix merges (`O(n)` merges, no
/// subtraction). Merging order is fixed, so the result is deterministic.
pub(crate) fn leave_one_out<T, F>(blocks: &[T], merge: F) -> Result<Vec<T>>
where
    T: Clone + Default,
    F: Fn(&mut T, &T) -> Result<()>,
{
    let count = blocks.len();
    // prefix[b] = B_0 + ... + B_{b-1}
    let mut prefix = Vec::with_capacity(count);
    let mut running = T::default();
    for block in blocks {
        prefix.push(running.clone());
        merge(&mut running, block)?;
    }
    // Walk back, keeping suffix = B_{b+1} + ... + B_{n-1}.
    let mut out = vec![T::default(); count];
    let mut suffix = T::default();
    for b in (0..count).rev() {
        let mut all_but = std::mem::take(&mut prefix[b]);
        merge(&mut all_but, &suffix)?;
        out[b] = all_but;
        merge(&mut suffix, &blocks[b])?;
    }
    Ok(out)
}
