//! The built-in analyses of SPEC §5 on a compiled task.
//!
//! Each returns findings with shortest witness traces (see [`crate::model`]). To keep the
//! output short, findings that differ only by a `::` copy slot are reported once: deadlocks
//! and livelocks by the set of active leaves, blocked events by (leaf, event), failures and
//! nondeterminism by the event with its slots removed.
//!
//! # Complexity
//! Every check is `O(n + m)` on the compiled automaton (`n` states, `m` transitions), the
//! blocked-event check `O(Σ_s a_s · d)` with `a_s` active instances and `d` the local
//! out-degree; livelocks use one iterative Tarjan pass.

use std::collections::{BTreeMap, BTreeSet, VecDeque};

use tdlkit_automata::{EventId, StateId, Status};

use crate::model::{Model, INF};
use crate::report::{Finding, Kind};

/// Reachable non-final states without moves.
pub(crate) fn deadlocks(m: &Model) -> Vec<Finding> {
    let mut seen: BTreeSet<Vec<(String, String)>> = BTreeSet::new();
    let mut out = Vec::new();
    for &s in &m.order {
        if m.a.status(s).is_some() || !m.a.edges(s).is_empty() {
            continue;
        }
        let sig = signature(m, s);
        if !seen.insert(sig) {
            continue;
        }
        let steps = m.path_to(s);
        let mut f = Finding::new(
            Kind::Deadlock,
            format!("deadlock: `{}` can make no move", m.describe(s)),
        );
        f.trace = m.names(&steps);
        f.spans = m.spans_at(s);
        f.notes.push(
            "the state is not final and no event or ε-move leaves it: the task stops here without a result"
                .into(),
        );
        explain_waiting(m, s, &mut f);
        out.push(f);
    }
    out
}

/// Active leaves and their local states, copy slots removed: groups symmetric findings.
fn signature(m: &Model, s: StateId) -> Vec<(String, String)> {
    let mut v: Vec<(String, String)> = m
        .active(s)
        .into_iter()
        .map(|(i, q)| {
            let inst = &m.c.instances[i];
            (inst.base_name().to_owned(), inst.states[q].clone())
        })
        .collect();
    v.sort();
    v.dedup();
    v
}

/// Notes on what each active instance is waiting for in `s`.
fn explain_waiting(m: &Model, s: StateId, f: &mut Finding) {
    for (i, q) in m.active(s) {
        let p = m.procs[i];
        let inst = &m.c.instances[i];
        let wants: Vec<String> = p
            .transitions
            .iter()
            .filter(|t| t.0 as usize == q)
            .filter_map(|t| t.1)
            .filter_map(|e| m.events[i][e as usize])
            .map(|e| format!("`{}`", m.event_name(e)))
            .collect::<BTreeSet<_>>()
            .into_iter()
            .collect();
        if !wants.is_empty() {
            f.notes.push(format!(
                "`{}` in `{}` waits for {}, which the composition does not enable",
                inst.name,
                inst.states[q],
                wants.join(", ")
            ));
        }
    }
}

/// States from which a final state (any status, bound included) can be reached.
pub(crate) fn coaccessible_to_final(m: &Model) -> Vec<bool> {
    let a = m.a;
    let rev = a.reverse();
    let mut co = vec![false; a.num_states()];
    let mut stack: Vec<StateId> = (0..a.num_states())
        .map(|s| StateId(s as u32))
        .filter(|&s| a.status(s).is_some())
        .collect();
    for s in &stack {
        co[s.index()] = true;
    }
    while let Some(s) = stack.pop() {
        for e in rev.edges(s) {
            if !co[e.target.index()] {
                co[e.target.index()] = true;
                stack.push(e.target);
            }
        }
    }
    co
}

/// Strongly connected components of the reachable states with `keep`, by an iterative
/// Tarjan: returns the component id of each state (`u32::MAX` outside).
fn sccs(m: &Model, keep: &[bool]) -> (Vec<u32>, u32) {
    let a = m.a;
    let n = a.num_states();
    let mut index = vec![u32::MAX; n];
    let mut low = vec![0u32; n];
    let mut on = vec![false; n];
    let mut comp = vec![u32::MAX; n];
    let mut stack: Vec<u32> = Vec::new();
    let mut next = 0u32;
    let mut ncomp = 0u32;
    for &root in &m.order {
        if !keep[root.index()] || index[root.index()] != u32::MAX {
            continue;
        }
        // (state, next edge position)
        let mut call: Vec<(u32, usize)> = vec![(root.0, 0)];
        index[root.index()] = next;
        low[root.index()] = next;
        next += 1;
        stack.push(root.0);
        on[root.index()] = true;
        while let Some(&mut (v, ref mut pos)) = call.last_mut() {
            let edges = a.edges(StateId(v));
            if *pos < edges.len() {
                let w = edges[*pos].target.index();
                *pos += 1;
                if !keep[w] {
                    continue;
                }
                if index[w] == u32::MAX {
                    index[w] = next;
                    low[w] = next;
                    next += 1;
                    stack.push(w as u32);
                    on[w] = true;
                    call.push((w as u32, 0));
                } else if on[w] {
                    low[v as usize] = low[v as usize].min(index[w]);
                }
            } else {
                call.pop();
                if let Some(&(u, _)) = call.last() {
                    low[u as usize] = low[u as usize].min(low[v as usize]);
                }
                if low[v as usize] == index[v as usize] {
                    loop {
                        let w = stack.pop().expect("tarjan stack");
                        on[w as usize] = false;
                        comp[w as usize] = ncomp;
                        if w == v {
                            break;
                        }
                    }
                    ncomp += 1;
                }
            }
        }
    }
    (comp, ncomp)
}

/// Closed cycles from which no final state can be reached: the bottom strongly connected
/// components with at least one move of the non-coaccessible part. A region that can only
/// end in a deadlock is left to [`deadlocks`]. One finding per set of active leaves.
pub(crate) fn livelocks(m: &Model, co: &[bool]) -> Vec<Finding> {
    let a = m.a;
    let keep: Vec<bool> = (0..a.num_states())
        .map(|s| m.dist[s] != INF && !co[s])
        .collect();
    if !keep.iter().any(|&k| k) {
        return Vec::new();
    }
    let (comp, ncomp) = sccs(m, &keep);
    let mut bottom = vec![true; ncomp as usize];
    let mut moves = vec![false; ncomp as usize];
    for s in 0..a.num_states() {
        if !keep[s] {
            continue;
        }
        let c = comp[s] as usize;
        for e in a.edges(StateId(s as u32)) {
            let t = e.target.index();
            if comp[t] as usize == c {
                moves[c] = true;
            } else {
                bottom[c] = false;
            }
        }
    }
    let mut seen: BTreeSet<Vec<String>> = BTreeSet::new();
    let mut done = vec![false; ncomp as usize];
    let mut out = Vec::new();
    for &s in &m.order {
        if !keep[s.index()] {
            continue;
        }
        let c = comp[s.index()] as usize;
        if done[c] || !bottom[c] || !moves[c] {
            continue;
        }
        done[c] = true;
        // The leaves active anywhere in the cycle.
        let mut leaves: BTreeSet<String> = BTreeSet::new();
        let mut events: BTreeSet<String> = BTreeSet::new();
        for q in 0..a.num_states() {
            if comp[q] as usize == c && keep[q] {
                for (i, _) in m.active(StateId(q as u32)) {
                    leaves.insert(m.c.instances[i].base_name().to_owned());
                }
                for e in a.edges(StateId(q as u32)) {
                    if !e.event.is_epsilon() && comp[e.target.index()] as usize == c {
                        events.insert(m.unslotted_name(e.event));
                    }
                }
            }
        }
        let sig: Vec<String> = leaves.iter().cloned().collect();
        if !seen.insert(sig.clone()) {
            continue;
        }
        let steps = m.path_to(s);
        let who = if sig.is_empty() {
            "the task".to_owned()
        } else {
            sig.iter()
                .map(|x| format!("`{x}`"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let mut f = Finding::new(
            Kind::Livelock,
            format!(
                "livelock: {who} can run for ever, no final state is reachable from `{}`",
                m.describe(s)
            ),
        );
        f.trace = m.names(&steps);
        f.spans = m.spans_at(s);
        let ev: Vec<String> = events.into_iter().map(|e| format!("`{e}`")).collect();
        f.notes.push(if ev.is_empty() {
            "the cycle consists of ε-moves only".to_owned()
        } else {
            format!(
                "from here the task can only cycle through {}",
                ev.join(", ")
            )
        });
        out.push(f);
    }
    out
}

/// No reachable success state.
pub(crate) fn unreachable_success(m: &Model) -> Vec<Finding> {
    if m.order
        .iter()
        .any(|&s| m.a.status(s) == Some(Status::Success))
    {
        return Vec::new();
    }
    let mut f = Finding::new(
        Kind::UnreachableSuccess,
        format!("task `{}` can never succeed", m.c.task),
    );
    let ends: BTreeSet<&str> = m
        .order
        .iter()
        .filter_map(|&s| m.a.status(s))
        .map(|s| s.as_str())
        .collect();
    f.notes.push(if ends.is_empty() {
        "no final state at all is reachable".to_owned()
    } else {
        format!(
            "the reachable final states are: {}",
            ends.into_iter().collect::<Vec<_>>().join(", ")
        )
    });
    if let Some(init) = m.a.initial() {
        f.spans = m.spans_at(init);
    }
    let t = m.prog.task(&m.c.task);
    let mut has_syncrec = false;
    if let Some(t) = t {
        has_syncrec = expr_has_syncrec(&t.body);
        f.fallback = Some((t.file, t.span, "this task".to_owned()));
    }
    if has_syncrec {
        f.notes.push(
            "`R ;; S` ends only when `R` fails, so its status is always failure (SPEC §2)".into(),
        );
    }
    let monitors: BTreeSet<&str> = m
        .procs
        .iter()
        .filter(|p| !p.status.contains(&Some(Status::Success)))
        .map(|p| p.name.as_str())
        .collect();
    if !monitors.is_empty() {
        f.notes.push(format!(
            "{} {} no success state: under `||` the composition ends only when it fails; `#` interrupts it instead",
            monitors
                .iter()
                .map(|x| format!("`{x}`"))
                .collect::<Vec<_>>()
                .join(", "),
            if monitors.len() == 1 { "has" } else { "have" }
        ));
    }
    vec![f]
}

fn expr_has_syncrec(e: &tdlkit_lang::ast::Expr) -> bool {
    use tdlkit_lang::ast::{BindOp, ExprKind};
    match &e.kind {
        ExprKind::Binder { op, left, right } => {
            *op == BindOp::SyncRec || expr_has_syncrec(left) || expr_has_syncrec(right)
        }
        ExprKind::Chain { operands, .. } => operands.iter().any(expr_has_syncrec),
        _ => false,
    }
}

/// Per state, whether event `e` is enabled in its ε-closure (the executor takes ε-moves
/// before it listens to behaviours).
fn enabled_in_closure(m: &Model, s: StateId, e: EventId, buf: &mut Vec<StateId>) -> bool {
    buf.clear();
    buf.push(s);
    let mut i = 0;
    while i < buf.len() {
        let q = buf[i];
        i += 1;
        if !m.a.successors(q, e).is_empty() {
            return true;
        }
        for x in m.a.successors(q, EventId::EPSILON) {
            if !buf.contains(&x.target) {
                buf.push(x.target);
            }
        }
    }
    false
}

/// An active instance in local state `q` whose process can take an uncontrollable event
/// there that the composite state does not enable (nor any state of its ε-closure).
pub(crate) fn blocked_uncontrollable(m: &Model) -> Vec<Finding> {
    let mut seen: BTreeSet<(String, String)> = BTreeSet::new();
    let mut out = Vec::new();
    let mut buf = Vec::new();
    for &s in &m.order {
        if m.a.status(s).is_some() {
            continue;
        }
        let active = m.active(s);
        for &(i, q) in &active {
            let p = m.procs[i];
            for &(from, ev, _) in &p.transitions {
                let Some(ev) = ev else { continue };
                if from as usize != q || p.events[ev as usize].controllable {
                    continue;
                }
                let Some(e) = m.events[i][ev as usize] else {
                    continue;
                };
                let inst = &m.c.instances[i];
                if enabled_in_closure(m, s, e, &mut buf) {
                    continue;
                }
                // Who else has the event and cannot take it now.
                let mut blockers = Vec::new();
                let mut cross_copy = false;
                for &(j, r) in &active {
                    if j == i || !m.events[j].contains(&Some(e)) {
                        continue;
                    }
                    let pj = m.procs[j];
                    let can = pj.transitions.iter().any(|t| {
                        t.0 as usize == r && t.1.and_then(|x| m.events[j][x as usize]) == Some(e)
                    });
                    if !can {
                        let ij = &m.c.instances[j];
                        blockers.push(format!("`{}` is in `{}`", ij.name, ij.states[r]));
                        cross_copy |= ij.copy().is_some() && ij.copy() != inst.copy();
                    }
                }
                // One finding per (leaf, event, local state, kind of blocking): copies of a
                // `::` would otherwise repeat the same race once per slot combination.
                let key = (
                    inst.base_name().to_owned(),
                    format!(
                        "{}|{}|{}|{}",
                        p.events[ev as usize].name,
                        inst.states[q],
                        blockers.is_empty(),
                        cross_copy
                    ),
                );
                if !seen.insert(key) {
                    continue;
                }
                let steps = m.path_to(s);
                let ename = m.event_name(e).to_owned();
                let mut f = Finding::new(
                    Kind::BlockedUncontrollable,
                    format!(
                        "`{}` can report `{}` in `{}`, but the task does not accept it here",
                        inst.name, ename, inst.states[q]
                    ),
                );
                f.trace = m.names(&steps);
                f.spans = m.spans_at(s);
                f.notes.push(if blockers.is_empty() {
                    format!(
                        "the composition does not enable `{ename}` here (SPEC §2: an event needs every live instance whose alphabet contains it, and each must be able to take it)"
                    )
                } else {
                    format!(
                        "`{ename}` is shared and {} and cannot take it",
                        blockers.join(", ")
                    )
                });
                if cross_copy {
                    f.notes.push(
                        "copies spawned by `::` synchronise with each other on shared events (SPEC §2): one copy's event waits for every other live copy".into(),
                    );
                }
                f.notes.push(
                    "if the behaviour reports it now, the executor records it as unexpected and ignores it (SPEC §4)".into(),
                );
                f.help = Some(
                    "order the starts (e.g. `tdl synth` with a property such as `never (Detect.watching && GoTo.idle)`), or compose with `#`/`||` so both are live together".into(),
                );
                out.push(f);
            }
        }
    }
    out
}

/// The bound state of `::` is reachable.
pub(crate) fn bound(m: &Model, copies: u32) -> Vec<Finding> {
    let Some(&s) = m
        .order
        .iter()
        .find(|&&s| m.a.status(s) == Some(Status::Bound))
    else {
        return Vec::new();
    };
    let steps = m.path_to(s);
    let last = m.last_live(&steps);
    let mut f = Finding::new(
        Kind::Bound,
        format!(
            "the bound of {copies} live `::` cop{} is reached: the analysis is an approximation",
            if copies == 1 { "y" } else { "ies" }
        ),
    );
    f.trace = m.names(&steps);
    f.spans = m.spans_at(last);
    f.notes.push(format!(
        "after this trace `R` succeeds again while every slot is taken, in `{}`",
        m.describe(last)
    ));
    f.help = Some("raise `--copies` to see further; the executor has no such bound".into());
    vec![f]
}

/// Per instance and local state, the compiled events that take it into a failure state.
pub(crate) fn failure_events(m: &Model) -> Vec<Vec<Vec<EventId>>> {
    m.c.instances
        .iter()
        .enumerate()
        .map(|(i, inst)| {
            let p = m.procs[i];
            let mut v = vec![Vec::new(); inst.states.len()];
            for &(from, ev, to) in &p.transitions {
                if p.status[to as usize] == Some(Status::Failure) {
                    if let Some(e) = ev.and_then(|x| m.events[i][x as usize]) {
                        v[from as usize].push(e);
                    }
                }
            }
            v
        })
        .collect()
}

/// Traces to the task's failure, grouped by the elementary failure that causes them: the
/// last event on the trace that takes an instance into one of its failure states.
pub(crate) fn failure_causes(m: &Model) -> Vec<Finding> {
    let a = m.a;
    let n = a.num_states();
    let fev = failure_events(m);
    let is_fail_edge = |s: StateId, e: EventId| -> bool {
        !e.is_epsilon() && m.active(s).iter().any(|&(i, q)| fev[i][q].contains(&e))
    };
    // Backward 0-1 search from the failure states over clean edges.
    let rev = a.reverse();
    let mut df = vec![INF; n];
    let mut next: Vec<(EventId, u32)> = vec![(EventId::EPSILON, u32::MAX); n];
    let mut dq = VecDeque::new();
    for (s, d) in df.iter_mut().enumerate() {
        if a.status(StateId(s as u32)) == Some(Status::Failure) {
            *d = 0;
            dq.push_back(StateId(s as u32));
        }
    }
    if dq.is_empty() {
        return Vec::new();
    }
    let mut settled = vec![false; n];
    while let Some(t) = dq.pop_front() {
        if settled[t.index()] {
            continue;
        }
        settled[t.index()] = true;
        for e in rev.edges(t) {
            let s = e.target;
            if is_fail_edge(s, e.event) {
                continue;
            }
            let w = u32::from(!e.event.is_epsilon());
            if df[t.index()] + w < df[s.index()] {
                df[s.index()] = df[t.index()] + w;
                next[s.index()] = (e.event, t.0);
                if w == 0 {
                    dq.push_front(s);
                } else {
                    dq.push_back(s);
                }
            }
        }
    }
    // Best failure edge per cause.
    let mut best: BTreeMap<String, (u32, StateId, EventId, StateId)> = BTreeMap::new();
    for &s in &m.order {
        let d = m.dist[s.index()];
        for e in a.edges(s) {
            if e.event.is_epsilon() || df[e.target.index()] == INF || !is_fail_edge(s, e.event) {
                continue;
            }
            let cost = d + 1 + df[e.target.index()];
            let key = m.unslotted_name(e.event);
            let better = !matches!(best.get(&key), Some(b) if b.0 <= cost);
            if better {
                best.insert(key, (cost, s, e.event, e.target));
            }
        }
    }
    let mut out = Vec::new();
    for (key, (_, s, e, t)) in best {
        let mut steps = m.path_to(s);
        steps.push((e, t));
        let mut cur = t;
        while a.status(cur) != Some(Status::Failure) {
            let (ev, nx) = next[cur.index()];
            steps.push((ev, StateId(nx)));
            cur = StateId(nx);
        }
        let failing: Vec<String> = m
            .active(s)
            .iter()
            .filter(|&&(i, q)| fev[i][q].contains(&e))
            .map(|&(i, _)| format!("`{}`", m.c.instances[i].name))
            .collect();
        let mut f = Finding::new(
            Kind::FailureCause,
            format!("the task fails when {} reports `{key}`", failing.join(", ")),
        );
        f.trace = m.names(&steps);
        f.spans = m.spans_at(m.last_live(&steps));
        f.notes.push(format!(
            "`{}` is the last elementary failure on this trace; the composition passes it up to the task",
            m.event_name(e)
        ));
        out.push(f);
    }
    out
}

/// States where one event leads to several states.
pub(crate) fn nondeterminism(m: &Model) -> Vec<Finding> {
    let mut seen: BTreeSet<String> = BTreeSet::new();
    let mut out = Vec::new();
    for &s in &m.order {
        let row = m.a.edges(s);
        for w in row.windows(2) {
            if w[0].event != w[1].event || w[0].event.is_epsilon() {
                continue;
            }
            let key = m.unslotted_name(w[0].event);
            if !seen.insert(key) {
                continue;
            }
            let targets = m.a.successors(s, w[0].event);
            let steps = m.path_to(s);
            let mut f = Finding::new(
                Kind::Nondeterminism,
                format!(
                    "`{}` leads to {} different states from `{}`",
                    m.event_name(w[0].event),
                    targets.len(),
                    m.describe(s)
                ),
            );
            f.trace = m.names(&steps);
            f.trace.push(m.event_name(w[0].event).to_owned());
            f.spans = m.spans_at(s);
            f.notes.push(format!(
                "the targets are {}; a supervisor cannot tell them apart by the events alone",
                targets
                    .iter()
                    .map(|t| format!("`{}`", m.describe(t.target)))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
            out.push(f);
        }
    }
    out
}
