$schema: "https://json-schema.org/draft/2020-12/schema"
$id: rheology.schema.yaml
title: rheology block (to be completed by the rheology stage)
type: object
