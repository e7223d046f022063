//! Rattler removal and the non-rattler contact number `z_nr` (docs/model.md, "Observables").
//!
//! A rattler is a particle that carries no load in the rigid network. In 2D a
//! frictionless disk needs at least 3 contacts to be held in place, so
//! particles with fewer than 3 contacts are removed, which may leave
//! neighbours short of contacts in turn; the removal repeats until every
//! remaining particle has at least 3 contacts among the remaining ones (the
//! remaining set is the 3-core of the contact graph, which does not depend on
//! the order of removal).
//!
//! ```
//! use jam_observables::rattlers::remove_rattlers;
//!
//! // K4 (every particle touches the other three) plus particle 4 touching 0 and 1.
//! let contacts = [[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3], [4, 0], [4, 1]];
//! let r = remove_rattlers(5, &contacts)?;
//! assert_eq!(r.rattler, vec![false, false, false, false, true]);
//! assert_eq!(r.n_rattlers, 1);
//! assert_eq!(r.contacts_remaining, 6);
//! assert_eq!(r.z_nr, 3.0); // 2 * 6 / 4
//! # Ok::<(), jam_observables::StatsError>(())
//! ```

use std::collections::VecDeque;

use crate::error::StatsError;

/// Fewest contacts (among non-rattlers) a non-rattler disk has in 2D.
pub const MIN_CONTACTS: usize = 3;

/// Result of [`remove_rattlers`].
#[derive(Debug, Clone, PartialEq)]
pub struct RattlerAnalysis {
    /// `rattler[i]` is true if particle `i` was removed.
    pub rattler: Vec<bool>,
    /// Number of rattlers, `N - N'`.
    pub n_rattlers: usize,
    /// Number of remaining (non-rattler) particles, `N'`.
    pub n_remaining: usize,
    /// Number of contacts `N_c` in the input list (duplicates included).
    pub n_contacts: usize,
    /// Number of contacts `N_c'` with both particles remaining.
    pub contacts_remaining: usize,
    /// Contact number `z = 2 N_c / N` over all particles (0 when `N = 0`).
    pub z: f64,
    /// Non-rattler contact number `z_nr = 2 N_c' / N'` (0 when no particle
    /// remains).
    pub z_nr: f64,
}

/// Finds the rattlers of a contact network of `n` particles and the
/// contact numbers `z` and `z_nr` (docs/model.md, "Observables").
///
/// `contacts` lists each contacting pair once, as particle indices
/// `[i, j]` in either order. Every entry counts as one contact: if the same
/// pair touches through two periodic images (possible only in tiny boxes) it
/// should appear twice and then gives each particle two contacts.
///
/// Removal is queue-based peeling in `O(N + N_c)` time and memory: every
/// particle with fewer than [`MIN_CONTACTS`] contacts is queued; removing it
/// lowers its remaining neighbours' counts, queueing those that drop below 3.
///
/// # Errors
/// [`StatsError::ContactOutOfRange`] if a contact names an index `>= n`;
/// [`StatsError::SelfContact`] if a contact joins a particle to itself.
pub fn remove_rattlers(n: usize, contacts: &[[u32; 2]]) -> Result<RattlerAnalysis, StatsError> {
    // Validate and count contacts per particle.
    let mut degree = vec![0_usize; n];
    for (index, &[i, j]) in contacts.iter().enumerate() {
        let (iu, ju) = (i as usize, j as usize);
        if iu >= n || ju >= n {
            return Err(StatsError::ContactOutOfRange { index, i, j, n });
        }
        if i == j {
            return Err(StatsError::SelfContact { index, particle: i });
        }
        degree[iu] += 1;
        degree[ju] += 1;
    }

    // Compressed adjacency lists: neighbours of p are adj[start[p]..start[p + 1]].
    let mut start = vec![0_usize; n + 1];
    for p in 0..n {
        start[p + 1] = start[p] + degree[p];
    }
    let mut fill = start.clone();
    let mut adj = vec![0_u32; start[n]];
    for &[i, j] in contacts {
        adj[fill[i as usize]] = j;
        fill[i as usize] += 1;
        adj[fill[j as usize]] = i;
        fill[j as usize] += 1;
    }

    // Peel: a particle is marked when queued; `degree` counts contacts with
    // unmarked particles for unmarked particles.
    let mut rattler = vec![false; n];
    let mut queue = VecDeque::new();
    for p in 0..n {
        if degree[p] < MIN_CONTACTS {
            rattler[p] = true;
            queue.push_back(p);
        }
    }
    while let Some(p) = queue.pop_front() {
        for &q in &adj[start[p]..start[p + 1]] {
            let q = q as usize;
            if !rattler[q] {
                degree[q] -= 1;
                if degree[q] < MIN_CONTACTS {
                    rattler[q] = true;
                    queue.push_back(q);
                }
            }
        }
    }

    let n_rattlers = rattler.iter().filter(|&&r| r).count();
    let n_remaining = n - n_rattlers;
    let contacts_remaining = contacts
        .iter()
        .filter(|&&[i, j]| !rattler[i as usize] && !rattler[j as usize])
        .count();
    let z = if n == 0 {
        0.0
    } else {
        2.0 * contacts.len() as f64 / n as f64
    };
    let z_nr = if n_remaining == 0 {
        0.0
    } else {
        2.0 * contacts_remaining as f64 / n_remaining as f64
    };
    Ok(RattlerAnalysis {
        rattler,
        n_rattlers,
        n_remaining,
        n_contacts: contacts.len(),
        contacts_remaining,
        z,
        z_nr,
    })
}
