//! Sums over a chunk of the sweep: contacts, energies, the largest overlap, displacement and
//! speed and a finiteness check, merged in chunk order (deterministic).

/// Sums over a chunk of work, combined in chunk order (deterministic).
#[derive(Debug, Clone, Copy)]
pub(crate) struct ChunkStats {
    pub contacts: usize,
    pub elastic: f64,
    pub max_overlap_ratio: f64,
    /// Index of the body with the largest overlap ratio (disc, or wall candidate).
    pub worst: usize,
    pub kinetic: f64,
    pub rotational: f64,
    pub potential: f64,
    pub max_disp2: f64,
    pub max_speed2: f64,
    /// A disc (index) whose centre crossed a wall (index).
    pub crossed: Option<(usize, usize)>,
    pub finite_check: f64,
}

impl Default for ChunkStats {
    fn default() -> Self {
        Self {
            contacts: 0,
            elastic: 0.0,
            max_overlap_ratio: 0.0,
            worst: 0,
            kinetic: 0.0,
            rotational: 0.0,
            potential: 0.0,
            max_disp2: 0.0,
            max_speed2: 0.0,
            crossed: None,
            finite_check: 0.0,
        }
    }
}

impl ChunkStats {
    /// Records a pair of disc `i` that interacts: its overlap `overlap` (m) relative to the
    /// smaller radius `r_min` (m) when they touch, and with `want` the pair and its elastic
    /// energy `elastic` (J).
    #[inline(always)]
    pub fn note_pair(&mut self, overlap: f64, r_min: f64, i: usize, elastic: f64, want: bool) {
        if overlap > 0.0 {
            self.note_ratio(overlap / r_min, i);
        }
        if want {
            self.contacts += 1;
            self.elastic += elastic;
        }
    }

    /// Keeps `ratio` and disc `i` if the ratio is the largest so far (the first of equal ones).
    #[inline(always)]
    pub fn note_ratio(&mut self, ratio: f64, i: usize) {
        if ratio > self.max_overlap_ratio {
            self.max_overlap_ratio = ratio;
            self.worst = i;
        }
    }

    pub fn merge(mut self, o: &ChunkStats) -> Self {
        self.contacts += o.contacts;
        self.elastic += o.elastic;
        if o.max_overlap_ratio > self.max_overlap_ratio {
            self.max_overlap_ratio = o.max_overlap_ratio;
            self.worst = o.worst;
        }
        self.kinetic += o.kinetic;
        self.rotational += o.rotational;
        self.potential += o.potential;
        self.max_disp2 = self.max_disp2.max(o.max_disp2);
        self.max_speed2 = self.max_speed2.max(o.max_speed2);
        self.crossed = self.crossed.or(o.crossed);
        self.finite_check += o.finite_check;
        self
    }
}
