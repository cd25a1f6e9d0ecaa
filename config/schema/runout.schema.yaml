$schema: "https://json-schema.org/draft/2020-12/schema"
$id: runout.schema.yaml
title: runout block (to be completed by the runout stage)
type: object
