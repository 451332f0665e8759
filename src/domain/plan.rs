//! A plan: each robot's weld order. Parsed and validated against a layout,
//! and written back in the same JSON shape.

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use super::layout::{Layout, RobotIndex, WeldIndex};
use super::validation::{Collector, ObjectReader, Problems, pointer_token, read_array, read_string};

/// Each robot's weld sequence, by index, in layout order of robots.
///
/// A `Plan` built by [`Plan::from_value`] or [`Plan::validate`] satisfies the
/// plan rules: every weld exactly once, on a robot that reaches it and
/// respects its pin.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Plan {
    /// `sequences[r]` is robot `r`'s weld order.
    pub sequences: Vec<Vec<WeldIndex>>,
}

impl Plan {
    /// A plan in which no robot has any weld (valid only for a layout without welds).
    pub fn empty(robots: usize) -> Plan {
        Plan { sequences: vec![Vec::new(); robots] }
    }

    /// Parses and validates a plan from JSON text.
    pub fn from_json_str(layout: &Layout, text: &str) -> Result<Plan, Problems> {
        let value: Value = serde_json::from_str(text).map_err(|e| Problems::malformed_json(&e))?;
        Plan::from_value(layout, &value)
    }

    /// Validates a plan document `{"sequences": {"R1": ["W3", ...], ...}}`.
    pub fn from_value(layout: &Layout, doc: &Value) -> Result<Plan, Problems> {
        let mut c = Collector::default();
        let mut plan = Plan::empty(layout.robots.len());
        if let Some(mut top) = ObjectReader::new(doc, "", &mut c) {
            if let Some(seqs) = top.required("sequences", &mut c) {
                read_sequences(layout, seqs, &mut plan, &mut c);
            }
            top.finish(&mut c);
        }
        if c.is_empty() {
            plan.validate(layout)?;
        }
        c.finish(plan)
    }

    /// Checks the plan rules, reporting every violation.
    pub fn validate(&self, layout: &Layout) -> Result<(), Problems> {
        let mut c = Collector::default();
        if self.sequences.len() != layout.robots.len() {
            c.push("/sequences", format!("expected {} robots, found {}", layout.robots.len(), self.sequences.len()));
            return c.finish(());
        }
        let mut seen: Vec<Option<(RobotIndex, usize)>> = vec![None; layout.welds.len()];
        for (r, seq) in self.sequences.iter().enumerate() {
            let robot = &layout.robots[r];
            for (i, &w) in seq.iter().enumerate() {
                let path = format!("/sequences/{}/{i}", pointer_token(&robot.id));
                let Some(weld) = layout.welds.get(w) else {
                    c.push(&path, format!("weld index {w} is out of range"));
                    continue;
                };
                if let Some((r0, i0)) = seen[w] {
                    c.push(
                        &path,
                        format!(
                            "weld {:?} appears more than once (also /sequences/{}/{i0})",
                            weld.id,
                            pointer_token(&layout.robots[r0].id)
                        ),
                    );
                    continue;
                }
                seen[w] = Some((r, i));
                if let Some(p) = weld.pinned
                    && p != r
                {
                    c.push(
                        &path,
                        format!("weld {:?} is pinned to robot {:?}, not {:?}", weld.id, layout.robots[p].id, robot.id),
                    );
                } else if !weld.reachable.contains(&r) {
                    c.push(&path, format!("robot {:?} cannot reach weld {:?}", robot.id, weld.id));
                }
            }
        }
        for (w, s) in seen.iter().enumerate() {
            if s.is_none() {
                c.push("/sequences", format!("weld {:?} is missing from every sequence", layout.welds[w].id));
            }
        }
        c.finish(())
    }

    /// The plan as JSON, `{"sequences": {robot id: [weld ids]}}`, robots in layout order.
    pub fn to_value(&self, layout: &Layout) -> Value {
        let mut seqs = Map::new();
        for (r, seq) in self.sequences.iter().enumerate() {
            let ids = seq.iter().map(|&w| Value::String(layout.welds[w].id.clone())).collect();
            seqs.insert(layout.robots[r].id.clone(), Value::Array(ids));
        }
        let mut top = Map::new();
        top.insert("sequences".into(), Value::Object(seqs));
        Value::Object(top)
    }

    /// The plan with robot and weld ids, as results carry it.
    pub fn document(&self, layout: &Layout) -> PlanDocument {
        let sequences = self
            .sequences
            .iter()
            .enumerate()
            .map(|(r, seq)| (layout.robots[r].id.clone(), seq.iter().map(|&w| layout.welds[w].id.clone()).collect()))
            .collect();
        PlanDocument { sequences: Sequences(sequences) }
    }

    /// The robot that does weld `w`, if any.
    pub fn robot_of(&self, w: WeldIndex) -> Option<RobotIndex> {
        self.sequences.iter().position(|s| s.contains(&w))
    }
}

/// A plan as it is written, `{"sequences": {robot id: [weld ids]}}`, robots in
/// layout order: the form results carry, so they read without the layout.
/// `PlanDocument::plan` turns it back into a validated plan.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct PlanDocument {
    /// Each robot's weld ids in order, by robot id.
    #[cfg_attr(feature = "openapi", schema(value_type = std::collections::BTreeMap<String, Vec<String>>))]
    pub sequences: Sequences,
}

impl PlanDocument {
    /// The document as a JSON value.
    pub fn to_value(&self) -> Value {
        let seqs = self
            .sequences
            .0
            .iter()
            .map(|(r, ws)| (r.clone(), Value::Array(ws.iter().cloned().map(Value::String).collect())))
            .collect();
        let mut top = Map::new();
        top.insert("sequences".into(), Value::Object(seqs));
        Value::Object(top)
    }

    /// The validated plan on `layout`.
    pub fn plan(&self, layout: &Layout) -> Result<Plan, Problems> {
        Plan::from_value(layout, &self.to_value())
    }
}

/// Robot id → weld ids, in order, written as a JSON object.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Sequences(pub Vec<(String, Vec<String>)>);

impl Serialize for Sequences {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_map(self.0.iter().map(|(r, ws)| (r, ws)))
    }
}

impl<'de> Deserialize<'de> for Sequences {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Sequences, D::Error> {
        struct Visit;
        impl<'de> serde::de::Visitor<'de> for Visit {
            type Value = Sequences;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("an object mapping robot ids to lists of weld ids")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<Sequences, A::Error> {
                let mut out = Vec::new();
                while let Some(entry) = map.next_entry::<String, Vec<String>>()? {
                    out.push(entry);
                }
                Ok(Sequences(out))
            }
        }
        d.deserialize_map(Visit)
    }
}

fn read_sequences(layout: &Layout, v: &Value, plan: &mut Plan, c: &mut Collector) {
    let Value::Object(map) = v else {
        c.push("/sequences", "must be an object mapping robot ids to lists of weld ids");
        return;
    };
    for (robot_id, list) in map {
        let rpath = format!("/sequences/{}", pointer_token(robot_id));
        let robot = layout.robot_index(robot_id);
        if robot.is_none() {
            c.push(&rpath, format!("unknown robot {robot_id:?}"));
        }
        let Some(items) = read_array(list, &rpath, c) else { continue };
        for (i, item) in items.iter().enumerate() {
            let path = format!("{rpath}/{i}");
            let Some(id) = read_string(item, &path, c) else { continue };
            match layout.weld_index(&id) {
                Some(w) => {
                    if let Some(r) = robot {
                        plan.sequences[r].push(w);
                    }
                }
                None => c.push(&path, format!("unknown weld {id:?}")),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::layout::tests::two_robot_doc;
    use serde_json::json;

    fn layout() -> Layout {
        Layout::from_value(&two_robot_doc()).unwrap()
    }

    #[test]
    fn valid_plan_round_trips() {
        let l = layout();
        let doc = json!({"sequences": {"R1": ["W1"], "R2": ["W3", "W2"]}});
        let p = Plan::from_value(&l, &doc).unwrap();
        assert_eq!(p.sequences, vec![vec![0], vec![2, 1]]);
        assert_eq!(p.to_value(&l), doc);
        let d = p.document(&l);
        assert_eq!(serde_json::to_value(&d).unwrap(), doc);
        assert_eq!(d.to_value(), doc);
        let back: PlanDocument = serde_json::from_value(doc).unwrap();
        assert_eq!(back, d);
        assert_eq!(back.plan(&l).unwrap(), p);
    }

    #[test]
    fn robots_left_out_have_no_welds() {
        let l = layout();
        let p = Plan::from_value(&l, &json!({"sequences": {"R2": ["W3", "W2"], "R1": ["W1"]}})).unwrap();
        assert_eq!(p.sequences[0], vec![0]);
        let mut doc = two_robot_doc();
        doc["workpieces"][0]["welds"] = json!([{"id": "W3", "start": [1500, 500], "end": [1500, 500]}]);
        let l2 = Layout::from_value(&doc).unwrap();
        let p2 = Plan::from_value(&l2, &json!({"sequences": {"R2": ["W3"]}})).unwrap();
        assert!(p2.sequences[0].is_empty());
    }

    #[test]
    fn every_violation_is_reported() {
        let l = layout();
        let doc = json!({"sequences": {"R1": ["W1", "W1", "W2", "W3", "W9"], "R7": []}, "x": 1});
        let got = Plan::from_value(&l, &doc).unwrap_err().0;
        let paths: Vec<_> = got.iter().map(|p| p.path.as_str()).collect();
        assert!(paths.contains(&"/sequences/R1/4"), "{got:?}");
        assert!(paths.contains(&"/sequences/R7"), "{got:?}");
        assert!(paths.contains(&"/x"), "{got:?}");
        // With the ids fixed, the rule violations surface.
        let doc = json!({"sequences": {"R1": ["W1", "W1", "W2", "W3"]}});
        let got = Plan::from_value(&l, &doc).unwrap_err().0;
        let msgs: Vec<_> = got.iter().map(|p| format!("{}: {}", p.path, p.message)).collect();
        assert!(msgs.iter().any(|m| m.starts_with("/sequences/R1/1") && m.contains("more than once")), "{msgs:?}");
        assert!(msgs.iter().any(|m| m.starts_with("/sequences/R1/2") && m.contains("pinned")), "{msgs:?}");
        assert!(msgs.iter().any(|m| m.starts_with("/sequences/R1/3") && m.contains("cannot reach")), "{msgs:?}");
    }

    #[test]
    fn missing_welds_are_reported() {
        let l = layout();
        let got = Plan::from_value(&l, &json!({"sequences": {"R1": ["W1"]}})).unwrap_err().0;
        assert_eq!(got.len(), 2);
        assert!(got.iter().all(|p| p.path == "/sequences" && p.message.contains("missing")));
    }
}
