-- Issue 26: a goal may be solved on several surfaces (a requirement sheet's conditions, one surface
-- each). Every surface a goal is solved on, its own included: the last run of any of them gives the
-- goal its duty to be solved, and the retention policy keeps their runs.
CREATE TABLE goal_surfaces (
    goal_id    INTEGER NOT NULL REFERENCES goals (id),
    surface_id INTEGER NOT NULL REFERENCES surfaces (id),
    PRIMARY KEY (goal_id, surface_id)
);
INSERT INTO goal_surfaces (goal_id, surface_id) SELECT id, surface_id FROM goals;
-- A finished run finds its surface's goals.
CREATE INDEX goal_surfaces_by_surface ON goal_surfaces (surface_id);
