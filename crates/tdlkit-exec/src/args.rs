//! Turning a leaf's arguments (typed by the compiler: numbers, points, poses, strings, names)
//! into behaviour parameters, against the values bound so far and the run's parameters.
//!
//! Resolution of an identifier, first match wins: a variable bound by an enclosing binder
//! (`R<v>`), a run parameter (`--param name=value`), a named goal or start of the world, the
//! name of a door of the world; otherwise the identifier itself as text (so `Follow(agent_A)`
//! receives `"agent_A"`).

use tdlkit_ir::Arg;
use tdlkit_sim::{Value, Vec2, World};

/// Values visible to a leaf: bound variables and run parameters.
#[derive(Clone, Debug, Default)]
pub struct Env {
    bound: Vec<(String, Value)>,
    params: Vec<(String, Value)>,
}

impl Env {
    /// An environment with the run's parameters.
    pub fn new(params: Vec<(String, Value)>) -> Env {
        Env {
            bound: Vec::new(),
            params,
        }
    }

    /// Binds (or rebinds) `name`.
    pub fn bind(&mut self, name: &str, value: Value) {
        if let Some(slot) = self.bound.iter_mut().find(|(n, _)| n == name) {
            slot.1 = value;
        } else {
            self.bound.push((name.to_owned(), value));
        }
    }

    /// The bound value of `name`.
    pub fn bound(&self, name: &str) -> Option<&Value> {
        self.bound.iter().find(|(n, _)| n == name).map(|(_, v)| v)
    }

    /// The run parameter `name`.
    pub fn param(&self, name: &str) -> Option<&Value> {
        self.params.iter().find(|(n, _)| n == name).map(|(_, v)| v)
    }

    /// Every bound variable, in binding order (for the trace).
    pub fn bindings(&self) -> &[(String, Value)] {
        &self.bound
    }
}

/// Parses a literal: a number, a point `(x, y)` or a pose `(x, y, θ)`, a quoted string.
pub fn parse_literal(text: &str) -> Option<Value> {
    let t = text.trim();
    if let Ok(x) = t.parse::<f64>() {
        return x.is_finite().then_some(Value::Number(x));
    }
    if t.len() >= 2 && t.starts_with('"') && t.ends_with('"') {
        return Some(Value::Text(t[1..t.len() - 1].to_owned()));
    }
    if t.starts_with('(') && t.ends_with(')') {
        let parts: Vec<f64> = t[1..t.len() - 1]
            .split(',')
            .map(|p| p.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .ok()?;
        if parts.iter().any(|x| !x.is_finite()) {
            return None;
        }
        return match parts[..] {
            [x, y] => Some(Value::Point(Vec2::new(x, y))),
            [x, y, th] => Some(Value::Pose(tdlkit_sim::Pose::new(x, y, th))),
            _ => None,
        };
    }
    None
}

/// Parses a run parameter given on the command line: a literal, `x,y` for a point, or text.
pub fn parse_param(text: &str) -> Value {
    if let Some(v) = parse_literal(text) {
        return v;
    }
    let parts: Vec<&str> = text.split(',').collect();
    if parts.len() == 2 || parts.len() == 3 {
        let nums: Option<Vec<f64>> = parts.iter().map(|p| p.trim().parse::<f64>().ok()).collect();
        if let Some(n) = nums {
            if n.iter().all(|x| x.is_finite()) {
                return if n.len() == 2 {
                    Value::Point(Vec2::new(n[0], n[1]))
                } else {
                    Value::Pose(tdlkit_sim::Pose::new(n[0], n[1], n[2]))
                };
            }
        }
    }
    Value::Text(text.to_owned())
}

/// Checks the names of run parameters against the task's instances: `name` must be an
/// identifier some leaf takes as an argument (or `goal`, the run's destination), and
/// `Process.option` must name a process the task has. The option itself is checked when an
/// instance of the process starts (its behaviour says which options it reads).
///
/// # Errors
/// The first unknown name, with what is known and the nearest name.
pub fn check_params<'a>(
    instances: &[tdlkit_ir::Instance],
    names: impl IntoIterator<Item = &'a str>,
) -> Result<(), String> {
    let mut params: Vec<&str> = instances
        .iter()
        .flat_map(|i| i.args.iter().filter_map(Arg::name))
        .chain(["goal"])
        .collect();
    params.sort_unstable();
    params.dedup();
    let mut processes: Vec<&str> = instances.iter().map(|i| i.process.as_str()).collect();
    processes.sort_unstable();
    processes.dedup();
    for name in names {
        let known = match name.split_once('.') {
            Some((process, option)) => !option.is_empty() && processes.contains(&process),
            None => params.contains(&name),
        };
        if known {
            continue;
        }
        let candidates = params
            .iter()
            .map(|p| p.to_string())
            .chain(processes.iter().map(|p| format!("{p}.")));
        let near = candidates
            .map(|c| {
                (
                    distance(&c, name.split_once('.').map_or(name, |(p, _)| p)),
                    c,
                )
            })
            .filter(|(d, _)| *d <= 2)
            .min();
        let hint = match near {
            Some((_, c)) if c.ends_with('.') => format!(
                "; did you mean `{c}{}`?",
                name.split_once('.').map_or("", |(_, o)| o)
            ),
            Some((_, c)) => format!("; did you mean `{c}`?"),
            None => String::new(),
        };
        return Err(match name.split_once('.') {
            Some((process, _)) => format!(
                "unknown run parameter `{name}`: the task has no process `{process}` (its processes: {}){hint}",
                processes.join(", ")
            ),
            None => format!(
                "unknown run parameter `{name}` (the task's parameters: {}; behaviour options are `Process.option`){hint}",
                params.join(", ")
            ),
        });
    }
    Ok(())
}

/// Levenshtein distance, for suggestions.
fn distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// The value of one argument of a leaf: a literal's value, or what its name names.
pub fn resolve(arg: &Arg, env: &Env, world: &World) -> Value {
    let name = match arg {
        Arg::Number(x) => return Value::Number(*x),
        Arg::Point([x, y]) => return Value::Point(Vec2::new(*x, *y)),
        Arg::Pose([x, y, t]) => return Value::Pose(tdlkit_sim::Pose::new(*x, *y, *t)),
        Arg::Text(s) => return Value::Text(s.clone()),
        Arg::Name(n) => n.as_str(),
    };
    if let Some(v) = env.bound(name) {
        return v.clone();
    }
    if let Some(v) = env.param(name) {
        return v.clone();
    }
    if let Some(p) = world.goal(name) {
        return Value::Point(p);
    }
    if let Some(p) = world.start(name) {
        return Value::Pose(p);
    }
    if let Some(d) = world.doors().iter().find(|d| d.name == name) {
        return Value::Door(d.clone());
    }
    Value::Text(name.to_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn literals() {
        assert_eq!(parse_literal("3.5"), Some(Value::Number(3.5)));
        assert_eq!(
            parse_literal("(1, -2)"),
            Some(Value::Point(Vec2::new(1.0, -2.0)))
        );
        assert_eq!(
            parse_literal("\"door-105\""),
            Some(Value::Text("door-105".into()))
        );
        assert_eq!(parse_literal("goal"), None);
        assert_eq!(parse_literal("(1, nan)"), None);
    }

    #[test]
    fn params_from_the_command_line() {
        assert_eq!(parse_param("0,4"), Value::Point(Vec2::new(0.0, 4.0)));
        assert_eq!(parse_param("2"), Value::Number(2.0));
        assert_eq!(parse_param("hall"), Value::Text("hall".into()));
    }

    fn name(n: &str) -> Arg {
        Arg::Name(n.into())
    }

    #[test]
    fn literals_are_values_whatever_is_bound() {
        // A string literal is its value, escapes read once (`"door\"7"` is `door"7`), and
        // never a name even if a variable of that name is bound.
        let mut env = Env::new(Vec::new());
        env.bind("door", Value::Number(1.0));
        let world = tdlkit_sim::WorldBuilder::new("w").build().unwrap();
        assert_eq!(
            resolve(&Arg::Text("door\"7".into()), &env, &world),
            Value::Text("door\"7".into())
        );
        assert_eq!(
            resolve(&Arg::Text("door".into()), &env, &world),
            Value::Text("door".into())
        );
        assert_eq!(
            resolve(&Arg::Pose([1.0, 2.0, 0.5]), &env, &world),
            Value::Pose(tdlkit_sim::Pose::new(1.0, 2.0, 0.5))
        );
    }

    #[test]
    fn bound_variables_shadow_parameters() {
        let mut env = Env::new(vec![("goal".into(), Value::Number(1.0))]);
        let world = tdlkit_sim::WorldBuilder::new("w").build().unwrap();
        assert_eq!(resolve(&name("goal"), &env, &world), Value::Number(1.0));
        env.bind("goal", Value::Number(2.0));
        assert_eq!(resolve(&name("goal"), &env, &world), Value::Number(2.0));
        assert_eq!(
            resolve(&name("agent_A"), &env, &world),
            Value::Text("agent_A".into())
        );
    }
}
