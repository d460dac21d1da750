//! Shared helpers for the integration tests: a seeded generator of random automata.
#![allow(dead_code)] // each test binary uses a different subset

use tdlkit_automata::{
    Alphabet, Automaton, AutomatonBuilder, EventId, EventInfo, Scope, StateId, Status,
};

/// A 64-bit linear congruential generator (Knuth's MMIX constants): reproducible, no deps.
pub struct Lcg(pub u64);

impl Lcg {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.0 ^ (self.0 >> 29)
    }

    /// Uniform-ish in `0..k` (`k > 0`).
    pub fn below(&mut self, k: u64) -> u64 {
        (self.next_u64() >> 11) % k
    }

    pub fn chance(&mut self, num: u64, den: u64) -> bool {
        self.below(den) < num
    }
}

/// What a random automaton may contain.
#[derive(Clone, Copy)]
pub struct Shape {
    pub max_states: u64,
    pub max_events: u64,
    pub epsilon: bool,
    pub deterministic: bool,
    pub statuses: bool,
    pub metadata: bool,
    pub state_names: bool,
}

impl Default for Shape {
    fn default() -> Self {
        Shape {
            max_states: 8,
            max_events: 4,
            epsilon: false,
            deterministic: true,
            statuses: false,
            metadata: false,
            state_names: false,
        }
    }
}

pub fn random_automaton(rng: &mut Lcg, shape: Shape) -> Automaton {
    let n = 1 + rng.below(shape.max_states);
    let k = 1 + rng.below(shape.max_events);
    let mut alphabet = Alphabet::new();
    for i in 0..k {
        let mut info = EventInfo::new(format!("e{i}")).with_controllable(rng.chance(1, 2));
        if shape.metadata {
            info.label = rng.chance(1, 2).then(|| format!("l{i}"));
            info.process = rng.chance(1, 2).then(|| "GoTo".to_string());
            info.instance = rng.chance(1, 3).then(|| "GoTo#1".to_string());
            info.copy = rng.chance(1, 3).then(|| rng.below(5) as u32);
            info.agent = rng.chance(1, 2).then(|| "A \"quoted\" é".to_string());
            info.scope = [Scope::Local, Scope::Shared, Scope::Global][rng.below(3) as usize];
        }
        alphabet.insert(info).unwrap();
    }
    let mut b = AutomatonBuilder::new(alphabet);
    b.add_states(n as usize);
    b.set_initial(StateId(rng.below(n) as u32));
    for s in 0..n as u32 {
        for e in 0..k as u32 {
            if rng.chance(3, 5) {
                b.add_transition(StateId(s), EventId(e), StateId(rng.below(n) as u32));
                if !shape.deterministic && rng.chance(1, 3) {
                    b.add_transition(StateId(s), EventId(e), StateId(rng.below(n) as u32));
                }
            }
        }
        if shape.epsilon && rng.chance(1, 5) {
            b.add_transition(StateId(s), EventId::EPSILON, StateId(rng.below(n) as u32));
        }
    }
    b.explicit_marking();
    for s in 0..n as u32 {
        if rng.chance(2, 5) {
            b.set_marked(StateId(s), true);
        }
        if shape.statuses {
            match rng.below(6) {
                0 => b.set_status(StateId(s), Status::Success),
                1 => b.set_status(StateId(s), Status::Failure),
                2 => b.set_status(StateId(s), Status::Bound),
                _ => {}
            }
        }
        if shape.state_names && rng.chance(4, 5) {
            b.set_state_name(StateId(s), format!("q{s}"));
        }
    }
    b.build().unwrap()
}

/// A generator from a compact description: `n` states, initial 0, events by name
/// (`!` suffix = controllable), transitions `(src, event index, dst)`, marked states.
pub fn gen(n: usize, events: &[&str], trans: &[(u32, u32, u32)], marked: &[u32]) -> Automaton {
    let mut alphabet = Alphabet::new();
    for e in events {
        let (name, c) = match e.strip_suffix('!') {
            Some(n) => (n, true),
            None => (*e, false),
        };
        alphabet
            .insert(EventInfo::new(name).with_controllable(c))
            .unwrap();
    }
    let mut b = AutomatonBuilder::new(alphabet);
    b.add_states(n);
    if n > 0 {
        b.set_initial(StateId(0));
    }
    b.explicit_marking();
    for &(s, e, t) in trans {
        let ev = if e == u32::MAX {
            EventId::EPSILON
        } else {
            EventId(e)
        };
        b.add_transition(StateId(s), ev, StateId(t));
    }
    for &m in marked {
        b.set_marked(StateId(m), true);
    }
    b.build().unwrap()
}

/// Transitions as sorted `(src, event name, dst)` triples.
pub fn named_transitions(a: &Automaton) -> Vec<(u32, String, u32)> {
    let mut v: Vec<_> = a
        .transitions()
        .map(|(s, e, t)| (s.0, a.alphabet().name(e).to_string(), t.0))
        .collect();
    v.sort();
    v
}
